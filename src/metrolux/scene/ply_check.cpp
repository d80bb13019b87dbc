#include "metrolux/scene/ply_check.h"

#include "metrolux/util/error.h"

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace metrolux {
namespace {

constexpr uint64_t kMaxCount = (1ull << 31) - 1;
constexpr size_t kMaxHeaderBytes = 1 << 20;
constexpr uint64_t kMaxListLength = 1 << 16;

enum class Kind { int_signed, int_unsigned, real };
struct Type {
  size_t size = 0;  // 0: unknown type name
  Kind kind = Kind::real;
};

Type type_of(std::string_view t) {
  if (t == "char" || t == "int8") return {1, Kind::int_signed};
  if (t == "uchar" || t == "uint8") return {1, Kind::int_unsigned};
  if (t == "short" || t == "int16") return {2, Kind::int_signed};
  if (t == "ushort" || t == "uint16") return {2, Kind::int_unsigned};
  if (t == "int" || t == "int32") return {4, Kind::int_signed};
  if (t == "uint" || t == "uint32") return {4, Kind::int_unsigned};
  if (t == "float" || t == "float32") return {4, Kind::real};
  if (t == "double" || t == "float64") return {8, Kind::real};
  return {};
}

struct Property {
  std::string name;
  Type type;        // of the value (of each list entry for a list)
  Type count_type;  // size 0: not a list
  bool is_face_indices = false;
};
struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool parse_count(std::string_view s, uint64_t& value) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && p == s.data() + s.size() && value <= kMaxCount;
}

// An ASCII value of `type`; integers as int64 in `as_int`.
bool parse_ascii_value(std::string_view s, const Type& type, int64_t& as_int) {
  if (type.kind == Kind::real) {
    std::string text(s);
    char* end = nullptr;
    std::strtod(text.c_str(), &end);
    as_int = 0;
    return end == text.c_str() + text.size() && !text.empty();
  }
  const char* b = s.data();
  if (!s.empty() && s[0] == '+') ++b;
  auto [p, ec] = std::from_chars(b, s.data() + s.size(), as_int);
  return ec == std::errc() && p == s.data() + s.size() && b != p;
}

class Checker {
 public:
  Checker(const std::string& path, std::string_view bytes) : path_(path), bytes_(bytes) {}

  void run() {
    size_t body = parse_header();
    const Element* vertex = nullptr;
    for (const auto& e : elements_)
      if (e.name == "vertex") vertex = &e;
    vertex_count_ = vertex ? vertex->count : 0;
    for (auto& e : elements_)
      for (auto& p : e.props)
        p.is_face_indices = e.name == "face" && p.count_type.size > 0 &&
                            (p.name == "vertex_indices" || p.name == "vertex_index") && p.type.kind != Kind::real;
    if (format_ == "ascii")
      check_ascii(body);
    else
      check_binary(body);
  }

 private:
  template <typename... Args>
  [[noreturn]] void bad(fmt::format_string<Args...> format, Args&&... args) const {
    fail("{}: malformed PLY: {}", path_, fmt::format(format, std::forward<Args>(args)...));
  }

  // Returns the offset of the body.
  size_t parse_header() {
    size_t pos = 0;
    int line_no = 0;
    bool saw_end = false;
    while (pos < bytes_.size() && pos < kMaxHeaderBytes) {
      size_t nl = bytes_.find('\n', pos);
      if (nl == std::string_view::npos) break;
      std::string_view line = bytes_.substr(pos, nl - pos);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      pos = nl + 1;
      ++line_no;
      if (line_no == 1) {
        if (line != "ply") bad("the file does not start with a 'ply' line");
        continue;
      }
      if (line == "end_header") {
        saw_end = true;
        break;
      }
      auto words = split_ws(line);
      if (words.empty()) bad("empty header line {}", line_no);
      const std::string_view key = words[0];
      if (key == "comment" || key == "obj_info") continue;
      if (key == "format") {
        if (!format_.empty()) bad("a second 'format' line (header line {})", line_no);
        if (words.size() != 3 || words[2] != "1.0" ||
            (words[1] != "ascii" && words[1] != "binary_little_endian" && words[1] != "binary_big_endian"))
          bad("unsupported format line '{}' (header line {})", line, line_no);
        format_ = words[1];
      } else if (key == "element") {
        if (format_.empty()) bad("'element' before the 'format' line (header line {})", line_no);
        Element e;
        if (words.size() != 3 || !parse_count(words[2], e.count))
          bad("bad element line '{}' (header line {}; expected 'element NAME COUNT', COUNT < 2^31)", line.substr(0, 80),
              line_no);
        e.name = words[1];
        elements_.push_back(e);
      } else if (key == "property") {
        if (elements_.empty()) bad("'property' before any 'element' (header line {})", line_no);
        Property p;
        if (words.size() == 5 && words[1] == "list") {
          p.count_type = type_of(words[2]);
          p.type = type_of(words[3]);
          p.name = words[4];
          if (p.count_type.size == 0 || p.count_type.kind == Kind::real || p.type.size == 0)
            bad("bad list property '{}' (header line {})", line.substr(0, 80), line_no);
        } else if (words.size() == 3) {
          p.type = type_of(words[1]);
          p.name = words[2];
          if (p.type.size == 0) bad("unknown property type '{}' (header line {})", words[1].substr(0, 32), line_no);
        } else {
          bad("bad property line '{}' (header line {})", line.substr(0, 80), line_no);
        }
        elements_.back().props.push_back(p);
      } else {
        bad("unknown header line {} '{}'", line_no, line.substr(0, 80));
      }
    }
    if (!saw_end) bad("no 'end_header' line (the header must end with a line that is exactly 'end_header')");
    if (format_.empty()) bad("no 'format' line");
    for (const auto& e : elements_)
      if (e.props.empty() && e.count > 0) bad("element '{}' has no properties", e.name);
    return pos;
  }

  void check_binary(size_t pos) {
    const bool little = format_ == "binary_little_endian";
    // Sizes first: the fixed part of every record must fit before anything is walked.
    uint64_t fixed = 0;
    for (const auto& e : elements_) {
      uint64_t record = 0;
      for (const auto& p : e.props) record += p.count_type.size > 0 ? p.count_type.size : p.type.size;
      fixed += record * e.count;
    }
    if (fixed > bytes_.size() - pos)
      fail(
          "{}: truncated binary PLY: the header's element counts need at least {} bytes after the header, the file "
          "has {}",
          path_, fixed, bytes_.size() - pos);
    const auto* data = reinterpret_cast<const unsigned char*>(bytes_.data());
    auto read_uint = [&](size_t at, size_t size) {
      uint64_t v = 0;
      for (size_t b = 0; b < size; ++b) v |= uint64_t(data[at + (little ? b : size - 1 - b)]) << (8 * b);
      return v;
    };
    auto as_signed = [](uint64_t v, const Type& t) -> int64_t {
      if (t.kind != Kind::int_signed) return static_cast<int64_t>(v);
      const unsigned bits = static_cast<unsigned>(8 * t.size);
      if (bits < 64 && (v >> (bits - 1)) & 1) return static_cast<int64_t>(v) - (int64_t(1) << bits);
      return static_cast<int64_t>(v);
    };
    for (const auto& e : elements_)
      for (uint64_t i = 0; i < e.count; ++i)
        for (const auto& p : e.props) {
          if (p.count_type.size == 0) {
            if (p.type.size > bytes_.size() - pos) truncated(e, i);
            pos += p.type.size;
            continue;
          }
          if (p.count_type.size > bytes_.size() - pos) truncated(e, i);
          const int64_t n = as_signed(read_uint(pos, p.count_type.size), p.count_type);
          pos += p.count_type.size;
          check_list_length(e, i, p, n);
          if (static_cast<uint64_t>(n) * p.type.size > bytes_.size() - pos) truncated(e, i);
          if (p.is_face_indices)
            for (int64_t k = 0; k < n; ++k)
              check_index(e, i, as_signed(read_uint(pos + static_cast<size_t>(k) * p.type.size, p.type.size), p.type));
          pos += static_cast<size_t>(n) * p.type.size;
        }
  }

  void check_ascii(size_t pos) {
    uint64_t values = 0;
    for (const auto& e : elements_) values += e.count * e.props.size();
    if (values > (bytes_.size() - pos) / 2)
      fail(
          "{}: truncated ASCII PLY: the header's element counts need {} values, more than the {} bytes after the "
          "header can hold",
          path_, values, bytes_.size() - pos);
    for (const auto& e : elements_)
      for (uint64_t i = 0; i < e.count; ++i) {
        // One record per line; blank lines between records are skipped.
        std::string_view line;
        do {
          if (pos >= bytes_.size()) truncated(e, i);
          size_t nl = bytes_.find('\n', pos);
          if (nl == std::string_view::npos) nl = bytes_.size();
          line = bytes_.substr(pos, nl - pos);
          pos = nl + 1;
          if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        } while (split_ws(line).empty());
        const auto words = split_ws(line);
        size_t w = 0;
        for (const auto& p : e.props) {
          int64_t v = 0;
          if (p.count_type.size > 0) {
            if (w >= words.size() || !parse_ascii_value(words[w], p.count_type, v)) bad_record(e, i);
            ++w;
            check_list_length(e, i, p, v);
            for (int64_t k = 0; k < v; ++k, ++w) {
              int64_t value = 0;
              if (w >= words.size() || !parse_ascii_value(words[w], p.type, value)) bad_record(e, i);
              if (p.is_face_indices) check_index(e, i, value);
            }
          } else {
            if (w >= words.size() || !parse_ascii_value(words[w], p.type, v)) bad_record(e, i);
            ++w;
          }
        }
        if (w != words.size()) bad_record(e, i);
      }
  }

  void check_list_length(const Element& e, uint64_t i, const Property& p, int64_t n) const {
    if (n < 0 || static_cast<uint64_t>(n) > kMaxListLength)
      bad("element '{}' {} of {}: list '{}' has length {}", e.name, i + 1, e.count, p.name, n);
    if (p.is_face_indices && n < 3) bad("face {} of {} has {} vertex indices (at least 3 needed)", i + 1, e.count, n);
  }
  void check_index(const Element& e, uint64_t i, int64_t index) const {
    if (index < 0 || static_cast<uint64_t>(index) >= vertex_count_)
      bad("{} {} of {}: vertex index {} out of range (the file has {} vertices)", e.name, i + 1, e.count, index,
          vertex_count_);
  }
  [[noreturn]] void truncated(const Element& e, uint64_t i) const {
    fail("{}: truncated PLY: element '{}' {} of {} ends past the end of the file ({} bytes)", path_, e.name, i + 1,
         e.count, bytes_.size());
  }
  [[noreturn]] void bad_record(const Element& e, uint64_t i) const {
    bad("element '{}' {} of {}: the line does not hold the values the header declares ({} properties)", e.name, i + 1,
        e.count, e.props.size());
  }

  const std::string& path_;
  std::string_view bytes_;
  std::string format_;
  std::vector<Element> elements_;
  uint64_t vertex_count_ = 0;
};

}  // namespace

void check_ply(const std::string& path, std::string_view bytes) { Checker(path, bytes).run(); }

}  // namespace metrolux
