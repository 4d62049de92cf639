// The two spaces a model lives in: plane strain (blocks are polygons in the y-z plane with
// u_y, u_z and a rotation about x) and full 3D (convex polyhedra with 6 degrees of freedom).
// The contact law, the damping and the stepper are written once against these traits.
#pragma once

namespace fdem {

/// Plane strain in the y-z plane: 3 DOF per block, edge contacts with 2 lump points.
struct plane_strain {
  static constexpr int dim = 2;     ///< translational DOF (y, z)
  static constexpr int rot = 1;     ///< rotational DOF (about x)
  static constexpr int points = 2;  ///< lump points per contact patch
  static constexpr int shear = 1;   ///< shear components per lump point
  static constexpr int inertia = 1; ///< stored inertia components (I_xx)
  static constexpr const char* name = "plane_strain";
};

/// Full 3D: 6 DOF per block, face contacts with 4 lump points.
struct space_3d {
  static constexpr int dim = 3;
  static constexpr int rot = 3;
  static constexpr int points = 4;
  static constexpr int shear = 2;
  static constexpr int inertia = 6; ///< symmetric tensor: xx, yy, zz, xy, xz, yz
  static constexpr const char* name = "3d";
};

/// Degree-of-freedom bits for constraints: translations then rotations, in global axes.
/// In plane strain only ux.. bits for y, z (uy, uz) and rx are meaningful.
enum dof : unsigned {
  dof_ux = 1u << 0,
  dof_uy = 1u << 1,
  dof_uz = 1u << 2,
  dof_rx = 1u << 3,
  dof_ry = 1u << 4,
  dof_rz = 1u << 5,
  dof_all = 63u,
  /// Rollers on an x = const boundary: no u_x and no rotation about y or z (plane strain).
  dof_plane_strain_rollers = dof_ux | dof_ry | dof_rz,
};

} // namespace fdem
