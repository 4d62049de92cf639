// A VTK XML file (https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html) built in
// memory: nested elements and DataArrays, written inline as ASCII or as raw appended binary (each
// array a UInt64 byte count then the bytes, in the host's byte order, which the root declares).
// No VTK library is needed; the file is handed to write_file_atomic whole.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace fdem::io::detail {

template <class V> struct vtk_type_name;
template <> struct vtk_type_name<double> { static constexpr const char* value = "Float64"; };
template <> struct vtk_type_name<float> { static constexpr const char* value = "Float32"; };
template <> struct vtk_type_name<std::int64_t> { static constexpr const char* value = "Int64"; };
template <> struct vtk_type_name<std::int32_t> { static constexpr const char* value = "Int32"; };
template <> struct vtk_type_name<std::uint8_t> { static constexpr const char* value = "UInt8"; };

inline bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

/// Shortest text that reads back to the same value (std::to_chars), integers as integers.
template <class V> void append_number(std::string& out, V v) {
  char buf[64];
  std::to_chars_result r{};
  if constexpr (std::is_same_v<V, std::uint8_t>)
    r = std::to_chars(buf, buf + sizeof buf, static_cast<int>(v));
  else
    r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

/// XML attribute text: &, <, > and " escaped.
inline std::string xml_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += ch;
    }
  }
  return out;
}

/// One VTK XML file under construction.
class vtk_document {
public:
  /// `type` is the dataset type ("UnstructuredGrid", "PolyData"); `binary` puts every numeric
  /// array in the appended section.
  vtk_document(const std::string& type, bool binary) : binary_(binary) {
    xml_ = "<?xml version=\"1.0\"?>\n<VTKFile type=\"" + type + "\" version=\"1.0\" byte_order=\"" +
           (host_is_little_endian() ? "LittleEndian" : "BigEndian") +
           "\" header_type=\"UInt64\">\n";
  }

  /// Opens element `tag` with `attributes` (already formatted: ` Name="x"`).
  void open(const std::string& tag, const std::string& attributes = {}) {
    indent();
    xml_ += "<" + tag + attributes + ">\n";
    open_.push_back(tag);
  }
  void close() {
    const std::string tag = open_.back();
    open_.pop_back();
    indent();
    xml_ += "</" + tag + ">\n";
  }

  /// A DataArray of `components` per tuple (Name omitted when `name` is empty).
  template <class V>
  void array(const std::string& name, int components, const std::vector<V>& values) {
    indent();
    xml_ += std::string("<DataArray type=\"") + vtk_type_name<V>::value + "\"";
    if (!name.empty()) xml_ += " Name=\"" + xml_escape(name) + "\"";
    xml_ += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    if (binary_) {
      xml_ += " format=\"appended\" offset=\"" + std::to_string(appended_.size()) + "\"/>\n";
      const std::uint64_t bytes = values.size() * sizeof(V);
      appended_.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
      if (bytes) appended_.append(reinterpret_cast<const char*>(values.data()), bytes);
      return;
    }
    xml_ += " format=\"ascii\">\n";
    const std::size_t per_line = components > 1 ? static_cast<std::size_t>(components) : 9;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i % per_line == 0) indent(1);
      append_number(xml_, values[i]);
      xml_ += (i + 1) % per_line == 0 || i + 1 == values.size() ? '\n' : ' ';
    }
    indent();
    xml_ += "</DataArray>\n";
  }

  /// A one-string String array, always inline (ASCII: the bytes as numbers, 0-terminated).
  void string_array(const std::string& name, const std::string& value) {
    indent();
    xml_ += "<DataArray type=\"String\" Name=\"" + xml_escape(name) +
            "\" NumberOfTuples=\"1\" format=\"ascii\">\n";
    indent(1);
    for (unsigned char ch : value)
      xml_ += std::to_string(static_cast<int>(ch)) + " ";
    xml_ += "0\n";
    indent();
    xml_ += "</DataArray>\n";
  }

  /// A one-value numeric FieldData array, always inline.
  template <class V> void field_value(const std::string& name, V value) {
    indent();
    xml_ += std::string("<DataArray type=\"") + vtk_type_name<V>::value + "\" Name=\"" +
            xml_escape(name) + "\" NumberOfTuples=\"1\" format=\"ascii\">\n";
    indent(1);
    append_number(xml_, value);
    xml_ += "\n";
    indent();
    xml_ += "</DataArray>\n";
  }

  /// The whole file: open elements closed, then the appended section, then the root.
  std::string finish() {
    while (!open_.empty())
      close();
    if (binary_) {
      xml_ += "  <AppendedData encoding=\"raw\">\n   _";
      xml_ += appended_;
      xml_ += "\n  </AppendedData>\n";
    }
    xml_ += "</VTKFile>\n";
    return std::move(xml_);
  }

private:
  void indent(int extra = 0) { xml_.append(2 * (open_.size() + 1 + extra), ' '); }

  bool binary_;
  std::string xml_, appended_;
  std::vector<std::string> open_;
};

} // namespace fdem::io::detail
