// A full structural check of a PLY file before Open3D's reader (RPly) sees it. RPly trusts the header: a
// list where a coordinate is expected, a repeated element or a count larger than the data lets it write
// past its buffers. Here the header is parsed completely and the data is walked element by element
// (ascii tokens, or binary rows with their list counts), so Open3D only ever reads a consistent file.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io_internal.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"

namespace sarbench::maps::internal {
namespace {

struct PlyProperty {
  std::string name;
  int size = 0;        // bytes of a value
  int count_size = 0;  // bytes of a list's count, 0 for a scalar
  bool count_signed = false;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

/// Bytes of a PLY scalar type, 0 for an unknown name.
int type_size(const std::string& t) {
  static const std::pair<const char*, int> kTypes[] = {
      {"char", 1},   {"int8", 1},    {"uchar", 1},  {"uint8", 1},  {"short", 2}, {"int16", 2},
      {"ushort", 2}, {"uint16", 2},  {"int", 4},    {"int32", 4},  {"uint", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, size] : kTypes)
    if (t == name) return size;
  return 0;
}

bool is_signed(const std::string& t) {
  return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
}

// Elements beyond this many rows are refused before any allocation (Open3D would reserve them).
constexpr long long kMaxRows = 1LL << 31;

struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
};

// `element NAME COUNT` (the rest of line `ls`, at `where`).
PlyElement parse_element(std::istringstream& ls, const std::string& where,
                         const std::vector<PlyElement>& elements) {
  PlyElement e;
  std::string count, rest;
  ls >> e.name >> count >> rest;
  char* end = nullptr;
  errno = 0;
  e.count = std::strtoll(count.c_str(), &end, 10);
  if (e.name.empty() || count.empty() || *end != '\0' || errno == ERANGE || e.count < 0 || !rest.empty())
    throw InputError(where, "expected 'element NAME COUNT' with a count of 0 or more");
  if (e.count > kMaxRows)
    throw InputError(where, "element '" + e.name + "' has " + count + " rows, more than " +
                                std::to_string(kMaxRows) + " are not supported");
  for (const PlyElement& o : elements)
    if (o.name == e.name) throw InputError(where, "element '" + e.name + "' is declared twice");
  return e;
}

// `property TYPE NAME` or `property list COUNT_TYPE VALUE_TYPE NAME`, of the last element.
void parse_property(std::istringstream& ls, const std::string& where, std::vector<PlyElement>& elements) {
  if (elements.empty()) throw InputError(where, "a property before any element");
  PlyProperty p;
  std::string type, rest;
  ls >> type;
  if (type == "list") {
    std::string count_type, value_type;
    ls >> count_type >> value_type >> p.name >> rest;
    p.count_size = type_size(count_type);
    p.count_signed = is_signed(count_type);
    p.size = type_size(value_type);
    if (p.count_size == 0 || p.size == 0 || count_type == "float" || count_type == "float32" ||
        count_type == "double" || count_type == "float64")
      throw InputError(where,
                       "expected 'property list COUNT_TYPE VALUE_TYPE NAME' with an integer count type");
  } else {
    ls >> p.name >> rest;
    p.size = type_size(type);
    if (p.size == 0) throw InputError(where, "unknown PLY property type '" + type + "'");
  }
  if (p.name.empty() || !rest.empty()) throw InputError(where, "expected 'property TYPE NAME'");
  auto& props = elements.back().properties;
  if (std::any_of(props.begin(), props.end(), [&](const PlyProperty& o) { return o.name == p.name; }))
    throw InputError(where,
                     "property '" + p.name + "' of element '" + elements.back().name + "' is declared twice");
  props.push_back(p);
}

// The header up to end_header: format, elements and their properties, each line checked.
PlyHeader parse_header(const std::string& path, std::ifstream& in) {
  std::string line;
  long line_no = 0;
  auto next_line = [&] {
    if (!std::getline(in, line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  if (!next_line() || line != "ply") throw InputError(path, "not a PLY file: the first line must be 'ply'");
  PlyHeader h;
  bool ended = false;
  while (next_line()) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    const std::string where = at_line(path, line_no);
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string version;
      ls >> h.format >> version;
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian")
        throw InputError(where, "unknown PLY format '" + h.format +
                                    "' (expected ascii, binary_little_endian or binary_big_endian)");
      if (version != "1.0")
        throw InputError(where, "unsupported PLY version '" + version + "' (expected 1.0)");
    } else if (key == "element") {
      h.elements.push_back(parse_element(ls, where, h.elements));
    } else if (key == "property") {
      parse_property(ls, where, h.elements);
    } else if (key == "end_header") {
      ended = true;
      break;
    } else {
      throw InputError(where, "unexpected PLY header line '" + line.substr(0, 40) + "'");
    }
  }
  if (!ended) throw InputError(path, "broken PLY header: no end_header line");
  if (h.format.empty()) throw InputError(path, "broken PLY header: no format line");
  return h;
}

// A vertex element with rows; x, y and z present, and the properties Open3D reads scalars.
void check_vertex(const std::string& path, const std::vector<PlyElement>& elements) {
  const auto vertex =
      std::find_if(elements.begin(), elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) throw InputError(path, "no 'vertex' element: a point cloud needs one");
  if (vertex->count == 0) throw InputError(path, "the vertex element has no rows: the cloud is empty");
  // The properties Open3D reads must be scalars; x, y and z must be there.
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"}) {
    const auto p = std::find_if(vertex->properties.begin(), vertex->properties.end(),
                                [&](const PlyProperty& q) { return q.name == name; });
    const bool required = name[1] == '\0';
    if (p == vertex->properties.end() && required)
      throw InputError(path, std::string("the vertex element has no '") + name + "' property");
    if (p != vertex->properties.end() && p->count_size != 0)
      throw InputError(path, std::string("vertex property '") + name + "' is a list, expected a number");
  }
}

// ASCII data: every element's rows as number tokens (a list's length first), nothing after them.
void walk_ascii(const std::string& path, std::ifstream& in, const std::vector<PlyElement>& elements) {
  std::istream_iterator<std::string> it(in), end;
  long long token = 0;
  auto next = [&](const PlyElement& e, long long row) -> double {
    if (it == end)
      throw InputError(path, "the data ends inside row " + std::to_string(row) + " of element '" + e.name +
                                 "' (the header announces " + std::to_string(e.count) + " rows)");
    const std::string& t = *it;
    char* stop = nullptr;
    const double v = std::strtod(t.c_str(), &stop);
    if (stop == t.c_str() || *stop != '\0')
      throw InputError(
          path, "data token " + std::to_string(token) + " ('" + t.substr(0, 20) + "') is not a number");
    ++it;
    ++token;
    return v;
  };
  for (const PlyElement& e : elements)
    for (long long row = 0; row < e.count; ++row)
      for (const PlyProperty& p : e.properties) {
        if (p.count_size == 0) {
          next(e, row);
          continue;
        }
        const double n = next(e, row);
        // The range test comes first: casting a value beyond long long is undefined.
        if (!(n >= 0 && n <= 1e9) || n != std::floor(n))
          throw InputError(path, "list '" + p.name + "' in row " + std::to_string(row) + " of element '" +
                                     e.name + "' has a bad length");
        for (long long k = 0; k < static_cast<long long>(n); ++k) next(e, row);
      }
  if (it != end) throw InputError(path, "data continues after the rows the header announces");
}

// Binary data: rows of fixed size skipped whole, rows with lists walked by their counts; the file must end
// with the last row.
void walk_binary(const std::string& path, std::ifstream& in, const std::vector<PlyElement>& elements,
                 bool big_endian) {
  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const long long file_size = in.tellg();
  long long pos = data_start;
  auto ends_inside = [&](const PlyElement& e, long long row) {
    return InputError(path, "the data ends inside row " + std::to_string(row) + " of element '" + e.name +
                                "' (the header announces " + std::to_string(e.count) + " rows)");
  };
  // The data is walked front to back: skipped bytes are ignored in the stream's buffer, never sought.
  in.seekg(data_start);
  const auto check_room = [&](long long bytes, const PlyElement& e, long long row) {
    if (bytes > file_size - pos) throw ends_inside(e, row);
    pos += bytes;
  };
  const auto skip = [&](long long bytes, const PlyElement& e, long long row) {
    check_room(bytes, e, row);
    in.ignore(bytes);
  };
  for (const PlyElement& e : elements) {
    const bool fixed = std::all_of(e.properties.begin(), e.properties.end(),
                                   [](const PlyProperty& p) { return p.count_size == 0; });
    if (fixed) {  // one check and one seek for the whole element
      long long row_bytes = 0;
      for (const PlyProperty& p : e.properties) row_bytes += p.size;
      if (row_bytes > 0 && e.count > (file_size - pos) / row_bytes)
        throw ends_inside(e, (file_size - pos) / row_bytes);
      pos += row_bytes * e.count;
      in.seekg(pos);
      continue;
    }
    for (long long row = 0; row < e.count; ++row)
      for (const PlyProperty& p : e.properties) {
        if (p.count_size == 0) {
          skip(p.size, e, row);
          continue;
        }
        check_room(p.count_size, e, row);
        unsigned char b[4] = {0, 0, 0, 0};
        in.read(reinterpret_cast<char*>(b), p.count_size);
        if (big_endian) std::reverse(b, b + p.count_size);
        std::uint32_t u = 0;
        std::memcpy(&u, b, 4);  // little-endian host (x86-64, arm64)
        long long n = u;
        if (p.count_signed) {
          const int bits = 8 * p.count_size;
          if (bits < 32 && (u >> (bits - 1)) & 1u) n = -1;
          if (bits == 32) n = static_cast<std::int32_t>(u);
        }
        if (n < 0)
          throw InputError(path, "list '" + p.name + "' in row " + std::to_string(row) + " of element '" +
                                     e.name + "' has a negative length");
        skip(n * p.size, e, row);
      }
  }
  if (pos != file_size)
    throw InputError(path,
                     std::to_string(file_size - pos) + " bytes of data follow the rows the header announces");
}

}  // namespace

void check_ply(const std::string& path) {
  std::ifstream in = open_input_file(path, "world file");
  const PlyHeader h = parse_header(path, in);
  check_vertex(path, h.elements);
  if (h.format == "ascii")
    walk_ascii(path, in, h.elements);
  else
    walk_binary(path, in, h.elements, h.format == "binary_big_endian");
}

}  // namespace sarbench::maps::internal
