// Umbrella header: includes every public fdem header. Append new public headers to the list below
// (clang-format keeps it sorted).
#pragma once

// public headers
#include "fdem/detail/require.hpp"
#include "fdem/version.hpp"
