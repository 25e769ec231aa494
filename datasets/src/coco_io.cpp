// COCO ground truth and results files, parsed with simdjson (on demand, at parse speed);
// a malformed file is parsed again with nlohmann::json only to say at which line and column it breaks.
#include <fcntl.h>
#include <simdjson.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/datasets/coco.hpp"

namespace sarbench::datasets {
namespace {

namespace dom = simdjson::dom;
using namespace std::string_view_literals;

dom::element parse_file(dom::parser& parser, const std::string& path) {
  require_regular_file(path, "COCO JSON file");
  dom::element doc;
  const simdjson::error_code err = parser.load(path).get(doc);
  if (!err) return doc;
  if (err == simdjson::IO_ERROR) throw InputError(path, "cannot open for reading");
  std::ifstream in(path);
  try {  // nlohmann names the line and column
    [[maybe_unused]] const nlohmann::json j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    const std::string what = e.what();
    throw InputError(path, "malformed JSON: " + what.substr(what.find(']') + 2));
  }
  throw InputError(path, std::string("malformed JSON: ") + simdjson::error_message(err));
}

bool has(dom::object o, const char* key) {
  return !o.at_key(key).error();
}

// The field readers take the entry's location as a callable, so that the string naming it is built only
// when something is wrong (a results file has half a million entries).
template <class Where>
double number(dom::object o, const char* key, const Where& where) {
  double v = 0;
  if (o.at_key(key).get_double().get(v))
    throw InputError(where(), std::string("missing or non-numeric '") + key + "'");
  if (!std::isfinite(v)) throw InputError(where(), std::string("'") + key + "' is not finite");
  return v;
}

// Ids are read exactly as integers (a double would merge 2^53 and 2^53 + 1). An integral number written
// as a double (1.0) is the same key for pycocotools' Python dicts, so it is accepted within 2^53; 1.5,
// booleans, strings and integers beyond int64 are refused with the field named.
template <class Where>
std::int64_t integer_id(dom::object o, const char* key, const Where& where) {
  const auto field = o.at_key(key);
  std::int64_t id = 0;
  if (!field.get_int64().get(id)) return id;
  if (field.error()) throw InputError(where(), std::string("missing '") + key + "'");
  double v = 0;
  if (field.is_uint64())
    throw InputError(where(), std::string("'") + key + "' is beyond the 64-bit integer range");
  if (field.get_double().get(v))
    throw InputError(where(), std::string("'") + key + "' must be an integer id");
  if (!(std::abs(v) <= 9007199254740992.0) || v != std::floor(v))
    throw InputError(where(), std::string("'") + key + "' must be an integer id, not " + std::to_string(v));
  return static_cast<std::int64_t>(v);
}

// Image sizes in pixels: whole numbers that fit an int.
template <class Where>
int pixels(dom::object o, const char* key, const Where& where) {
  const double v = number(o, key, where);
  if (!(v >= 0 && v <= 2147483647.0))
    throw InputError(where(), std::string("'") + key + "' must be 0 to 2147483647 pixels");
  return static_cast<int>(v);
}

// pycocotools tests a flag for truth: 0/1 and false/true are both written by tools in the wild.
bool flag(dom::object o, const char* key) {
  const auto field = o.at_key(key);
  bool b = false;
  if (!field.get_bool().get(b)) return b;
  double v = 0;
  return !field.get_double().get(v) && v != 0;
}

std::string_view text(dom::object o, const char* key) {
  std::string_view s;
  if (o.at_key(key).get_string().get(s)) return {};
  return s;
}

template <class Where>
Box box(dom::object o, const Where& where) {
  dom::array a;
  if (o.at_key("bbox").get_array().get(a) || a.size() != 4)
    throw InputError(where(), "expected 'bbox': [x, y, w, h]");
  Box b;
  double* f[4] = {&b.x, &b.y, &b.w, &b.h};
  int k = 0;
  for (dom::element v : a) {
    if (v.get_double().get(*f[k])) throw InputError(where(), "bbox values must be numbers");
    if (!std::isfinite(*f[k])) throw InputError(where(), "bbox values must be finite");
    ++k;
  }
  if (b.w < 0 || b.h < 0) throw InputError(where(), "negative box size");
  return b;
}

// The location of entry `i` of list `list` in `path`, e.g. "gt.json: images[3]".
auto entry(const std::string& path, const char* list, std::size_t i) {
  return [&path, list, i] { return path + ": " + list + "[" + std::to_string(i) + "]"; };
}

dom::array array_at(dom::object o, const char* key, const std::string& path) {
  dom::array a;
  if (o.at_key(key).get_array().get(a)) throw InputError(path, std::string("'") + key + "' must be a list");
  return a;
}

dom::object object_of(dom::element e, const std::string& where) {
  dom::object o;
  if (e.get_object().get(o)) throw InputError(where, "expected an object");
  return o;
}

std::string stem_of(const std::string& file_name) {
  return std::filesystem::path(file_name).stem().string();
}

}  // namespace

CocoGroundTruth load_coco_ground_truth(const std::string& path) {
  dom::parser parser;
  const dom::element doc = parse_file(parser, path);
  dom::object root;
  if (doc.get_object().get(root) || !has(root, "images") || !has(root, "annotations") ||
      !has(root, "categories"))
    throw InputError(path, "expected a COCO object with 'images', 'annotations' and 'categories'");
  CocoGroundTruth gt;
  std::unordered_set<std::int64_t> ids;
  std::size_t i = 0;
  for (dom::element e : array_at(root, "images", path)) {
    const auto where = entry(path, "images", i++);
    const dom::object im = object_of(e, where());
    const std::int64_t id = integer_id(im, "id", where);
    if (!ids.insert(id).second) throw InputError(where(), "duplicate image id " + std::to_string(id));
    gt.image_ids.push_back(id);
    if (const auto f = text(im, "file_name"); !f.empty()) gt.image_files[id] = std::string(f);
    if (has(im, "width") && has(im, "height"))
      gt.image_sizes[id] = {pixels(im, "width", where), pixels(im, "height", where)};
  }
  i = 0;
  for (dom::element e : array_at(root, "categories", path)) {
    const auto where = entry(path, "categories", i++);
    const dom::object c = object_of(e, where());
    const std::int64_t id = integer_id(c, "id", where);
    if (gt.category_names.count(id)) throw InputError(where(), "duplicate category id " + std::to_string(id));
    const auto name = text(c, "name");
    gt.category_names[id] = name.empty() ? std::to_string(id) : std::string(name);
    gt.category_ids.push_back(id);
  }
  std::sort(gt.image_ids.begin(), gt.image_ids.end());
  std::sort(gt.category_ids.begin(), gt.category_ids.end());
  std::unordered_set<std::int64_t> ann_ids;
  i = 0;
  for (dom::element e : array_at(root, "annotations", path)) {
    const auto where = entry(path, "annotations", i++);
    const dom::object a = object_of(e, where());
    GtAnnotation g;
    g.id = integer_id(a, "id", where);
    if (!ann_ids.insert(g.id).second)
      throw InputError(where(), "duplicate annotation id " + std::to_string(g.id));
    g.image_id = integer_id(a, "image_id", where);
    g.category_id = integer_id(a, "category_id", where);
    if (!ids.count(g.image_id))
      throw InputError(where(), "image_id " + std::to_string(g.image_id) + " is not in 'images'");
    g.bbox = box(a, where);
    g.area = number(a, "area", where);
    g.iscrowd = flag(a, "iscrowd");
    g.difficult = flag(a, "difficult");
    gt.annotations.push_back(g);
  }
  return gt;
}

namespace {

// What the results entries are joined with: images by file name or stem, categories by name, the ids the
// ground truth knows. One add() per entry, in file order, whatever parsed it.
class ResultsJoin {
 public:
  ResultsJoin(const CocoGroundTruth& gt, ResultsReport& report)
      : report_(report),
        images_(gt.image_ids.begin(), gt.image_ids.end()),
        cats_(gt.category_ids.begin(), gt.category_ids.end()) {
    for (const auto& [id, name] : gt.image_files) {
      by_name_.emplace(name, id);
      by_stem_.emplace(stem_of(name), id);
    }
    for (const auto& [id, name] : gt.category_names) category_by_name_.emplace(name, id);
  }

  // Entry `index` (1-based) with its image id, score and box read; `category_id(name_given)` reads the
  // category id, called only when the category name does not settle it (so a missing id is an error only
  // then, as the entry is read field by field).
  template <class CategoryId>
  void add(Detection d, std::int64_t index, std::string_view category_name, std::string_view file_name,
           const CategoryId& category_id, std::vector<Detection>& out) {
    d.id = index;
    d.area = d.bbox.w * d.bbox.h;
    ++report_.read;
    if (!category_name.empty()) {
      name_.assign(category_name);
      const auto it = category_by_name_.find(name_);
      if (it != category_by_name_.end()) {
        d.category_id = it->second;
        ++report_.mapped_by_category_name;
      } else {
        d.category_id = category_id(true);
      }
    } else {
      d.category_id = category_id(false);
    }
    if (!file_name.empty()) {
      name_.assign(file_name);
      std::int64_t joined = d.image_id;
      if (const auto it = by_name_.find(name_); it != by_name_.end())
        joined = it->second;
      else if (const auto st = by_stem_.find(stem_of(name_)); st != by_stem_.end())
        joined = st->second;
      if (joined != d.image_id) {
        if (report_.joined_by_file_name++ == 0)
          report_.first_joined_by_file_name = "[" + std::to_string(index - 1) + "]: '" + name_ +
                                              "' is image " + std::to_string(joined) + ", not " +
                                              std::to_string(d.image_id);
        d.image_id = joined;
      }
    }
    if (!images_.count(d.image_id)) {
      ++report_.unknown_image;
      return;
    }
    if (!cats_.count(d.category_id)) ++report_.unknown_category;
    out.push_back(d);
  }

 private:
  ResultsReport& report_;
  std::unordered_map<std::string, std::int64_t> by_name_, by_stem_, category_by_name_;
  std::unordered_set<std::int64_t> images_, cats_;
  std::string name_;
};

// The full reader: every entry through the DOM, every field checked with a message naming it.
std::vector<Detection> load_results_dom(const std::string& path, ResultsJoin& join) {
  dom::parser parser;
  const dom::element doc = parse_file(parser, path);
  dom::array list;
  if (doc.get_array().get(list))
    throw InputError(path, "expected a COCO results list [{image_id, category_id, bbox, score}]");
  std::vector<Detection> out;
  out.reserve(list.size());
  std::int64_t index = 0;
  for (dom::element e : list) {
    ++index;
    // The entry's position is only spelled out when something is wrong with it.
    const auto where = [&] { return path + ": [" + std::to_string(index - 1) + "]"; };
    dom::object r;
    if (e.get_object().get(r)) throw InputError(where(), "expected an object");
    Detection d;
    d.image_id = integer_id(r, "image_id", where);
    d.score = number(r, "score", where);
    d.bbox = box(r, where);
    const auto category_id = [&](bool name_given) {
      return !name_given || has(r, "category_id") ? integer_id(r, "category_id", where) : std::int64_t{-1};
    };
    join.add(d, index, text(r, "category_name"), text(r, "file_name"), category_id, out);
  }
  return out;
}

// A file mapped read-only with simdjson's padding after it (the pages past its end are anonymous zeros), so
// that the parser reads the page cache instead of a copy. False on any failure: read it the usual way.
// (A file truncated by another process while it is read would end the process with SIGBUS.)
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      size_ = static_cast<std::size_t>(st.st_size);
      const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
      length_ = (size_ + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
      void* base = ::mmap(nullptr, length_, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (base != MAP_FAILED) {
        if (::mmap(base, size_, PROT_READ, MAP_PRIVATE | MAP_FIXED | MAP_POPULATE, fd, 0) != MAP_FAILED)
          data_ = static_cast<char*>(base);
        else
          ::munmap(base, length_);
      }
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(data_, length_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  explicit operator bool() const { return data_ != nullptr; }
  simdjson::padded_string_view view() const { return simdjson::padded_string_view(data_, size_, length_); }
  /// Gives back the whole pages before byte `offset` (they are not read again).
  void release_before(std::size_t offset) const {
    const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    const std::size_t bytes = std::min(offset, size_) / page * page;
    if (bytes > released_) ::madvise(data_ + released_, bytes - released_, MADV_DONTNEED);
    released_ = std::max(released_, bytes);
  }

 private:
  char* data_ = nullptr;
  std::size_t size_ = 0, length_ = 0;
  mutable std::size_t released_ = 0;
};

// The fast reader, for files in the canonical form (each entry an object of image_id and category_id as
// integers, score and four finite bbox numbers with w, h >= 0, optionally category_name and file_name as
// strings, each key once as written, nothing else): simdjson's On-Demand API reads the entries straight from
// the text, without DOM's tape (about four times the file), and validates every value it keeps. Anything
// else, malformed JSON included, throws NotCanonical, and the DOM reader reads the file again and says what
// is wrong, so both give the same detections and the same errors.
struct NotCanonical {};
void fail(bool e) {
  if (e) throw NotCanonical{};
}

// One entry of the list, the `index`-th (1-based).
void read_entry(simdjson::ondemand::value item, std::int64_t index, ResultsJoin& join,
                std::vector<Detection>& out) {
  namespace od = simdjson::ondemand;
  od::object o;
  fail(item.get_object().get(o));
  Detection d;
  std::int64_t category = 0;
  std::string_view category_name, file_name;
  unsigned seen = 0;
  const auto once = [&](unsigned bit) {
    fail(seen & bit);
    seen |= bit;
  };
  for (auto item_field : o) {
    od::field field;
    fail(std::move(item_field).get(field));
    // The key as written (no unescaping into the parser's buffer): a key spelled with escapes is not one of
    // these, so such a file goes to the DOM reader.
    const od::raw_json_string key = field.key();
    od::value v = field.value();
    if (key.unsafe_is_equal("image_id"sv)) {
      once(1);
      fail(v.get_int64().get(d.image_id));
    } else if (key.unsafe_is_equal("category_id"sv)) {
      once(2);
      fail(v.get_int64().get(category));
    } else if (key.unsafe_is_equal("score"sv)) {
      once(4);
      fail(v.get_double().get(d.score) || !std::isfinite(d.score));
    } else if (key.unsafe_is_equal("bbox"sv)) {
      once(8);
      od::array a;
      fail(v.get_array().get(a));
      double* f[4] = {&d.bbox.x, &d.bbox.y, &d.bbox.w, &d.bbox.h};
      int k = 0;
      for (auto x : a) {
        fail(k == 4);
        fail(x.get_double().get(*f[k]) || !std::isfinite(*f[k]));
        ++k;
      }
      fail(k != 4 || d.bbox.w < 0 || d.bbox.h < 0);
    } else if (key.unsafe_is_equal("category_name"sv)) {
      once(16);
      fail(v.get_string().get(category_name));
    } else if (key.unsafe_is_equal("file_name"sv)) {
      once(32);
      fail(v.get_string().get(file_name));
    } else {
      throw NotCanonical{};
    }
  }
  fail((seen & 13) != 13);  // image_id, score and bbox
  const auto category_id = [&](bool name_given) {
    if (seen & 2) return category;
    fail(!name_given);  // the DOM reader's "missing 'category_id'"
    return std::int64_t{-1};
  };
  join.add(d, index, category_name, file_name, category_id, out);
}

// The entries of one JSON list document (nothing after it).
void read_list(simdjson::ondemand::parser& parser, simdjson::padded_string_view json, std::int64_t& index,
               ResultsJoin& join, std::vector<Detection>& out) {
  namespace od = simdjson::ondemand;
  od::document doc;
  od::array list;
  fail(parser.iterate(json).get(doc) || doc.get_array().get(list));
  for (auto item : list) {
    od::value v;
    fail(item.get(v));
    read_entry(v, ++index, join, out);
  }
  const char* rest = nullptr;
  fail(!doc.current_location().get(rest));  // in bounds after the list: trailing content
}

// The list read in pieces of about kPiece bytes, each cut after an entry's closing brace and its comma and
// parsed as a list of its own from a reused copy: simdjson's index (four bytes per token) is then the
// piece's, not the file's, and the mapped pages behind the piece are given back. A cut that falls inside a
// string leaves that piece with an unterminated string, which the parser refuses (the file then goes to
// the DOM reader), so a piece always holds whole entries.
constexpr std::size_t kPiece = std::size_t{8} << 20;

std::vector<Detection> read_pieces(const MappedFile& mapped, ResultsJoin& join) {
  const std::string_view text = mapped.view();
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  std::size_t b = 0, e = text.size();
  while (b < e && ws(text[b])) ++b;
  while (e > b && ws(text[e - 1])) --e;
  fail(e - b < 2 || text[b] != '[' || text[e - 1] != ']');
  const std::size_t end = e - 1;  // the list's closing bracket
  std::vector<Detection> out;
  out.reserve(text.size() / 80);  // about 90 bytes per entry in the files of detectors and scripts
  simdjson::ondemand::parser parser;
  std::vector<char> piece;
  std::int64_t index = 0;
  std::size_t pos = b + 1;
  while (pos < end && ws(text[pos])) ++pos;
  while (pos < end) {
    std::size_t cut = end, next = end;
    for (std::size_t at = pos + kPiece; at < end;) {
      const std::size_t brace = text.find('}', at);
      if (brace == std::string_view::npos || brace >= end) break;
      std::size_t c = brace + 1;
      while (c < end && ws(text[c])) ++c;
      if (c < end && text[c] == ',') {
        cut = brace + 1;
        next = c + 1;
        break;
      }
      at = brace + 1;
    }
    piece.resize(cut - pos + 2 + simdjson::SIMDJSON_PADDING);
    piece[0] = '[';
    std::copy(text.begin() + static_cast<std::ptrdiff_t>(pos),
              text.begin() + static_cast<std::ptrdiff_t>(cut), piece.begin() + 1);
    piece[cut - pos + 1] = ']';
    read_list(parser, simdjson::padded_string_view(piece.data(), cut - pos + 2, piece.size()), index, join,
              out);
    mapped.release_before(next);
    if (cut < end) {  // cut at a comma: an entry must follow (a trailing comma is malformed)
      pos = next;
      while (pos < end && ws(text[pos])) ++pos;
      fail(pos == end);
    } else {
      pos = end;
    }
  }
  return out;
}

std::optional<std::vector<Detection>> load_results_on_demand(const std::string& path, ResultsJoin& join) {
  try {
    const MappedFile mapped(path);
    if (mapped) return read_pieces(mapped, join);
    simdjson::padded_string copy;
    if (simdjson::padded_string::load(path).get(copy)) return std::nullopt;
    simdjson::ondemand::parser parser;
    std::vector<Detection> out;
    std::int64_t index = 0;
    read_list(parser, copy, index, join, out);
    return out;
  } catch (const NotCanonical&) {
    return std::nullopt;
  }
}

}  // namespace

std::vector<Detection> load_coco_results(const std::string& path, const CocoGroundTruth& gt,
                                         ResultsReport& report) {
  require_regular_file(path, "COCO JSON file");
  {
    ResultsReport fast_report;
    ResultsJoin join(gt, fast_report);
    if (std::optional<std::vector<Detection>> out = load_results_on_demand(path, join)) {
      report = fast_report;
      report.read_on_demand = true;
      return std::move(*out);
    }
  }
  ResultsJoin join(gt, report);
  return load_results_dom(path, join);
}

}  // namespace sarbench::datasets
