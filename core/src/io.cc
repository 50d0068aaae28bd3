#include "s2g/core/io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <system_error>
#include <tuple>
#include <unistd.h>

namespace s2g::core {
namespace fs = std::filesystem;

namespace {

std::string Quote(const fs::path& p) { return p.string(); }

Status CheckReadable(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Fail(Quote(path) + ": no such file");
  if (fs::is_directory(path, ec)) return Status::Fail(Quote(path) + ": is a directory, expected a file");
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Fail(Quote(path) + ": cannot open for reading");
  return Status::Ok();
}

// A file of data (a scan, a mesh): readable, and not empty.
Status CheckDataFile(const fs::path& path) {
  if (Status s = CheckReadable(path); !s) return s;
  std::error_code ec;
  if (fs::file_size(path, ec) == 0 && !ec) return Status::Fail(Quote(path) + ": empty file (0 bytes)");
  return Status::Ok();
}

// ------------------------------------------------------------------------------------------ PCD

// PCD's name of a field type ("F4", "U1", ...), for messages.
std::string FieldTypeName(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: return "I1";
    case pcl::PCLPointField::UINT8: return "U1";
    case pcl::PCLPointField::INT16: return "I2";
    case pcl::PCLPointField::UINT16: return "U2";
    case pcl::PCLPointField::INT32: return "I4";
    case pcl::PCLPointField::UINT32: return "U4";
    case pcl::PCLPointField::FLOAT32: return "F4";
    case pcl::PCLPointField::FLOAT64: return "F8";
    default: return "unknown (" + std::to_string(datatype) + ")";
  }
}

double FieldValue(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::nan("");
  }
}

// The expected size of the data section of a binary PCD, from its header; -1 if not binary.
// PCL 1.13 reads a truncated binary body without complaint, so we check the size ourselves.
// Walks an LZF stream (PCL's binary_compressed data; liblzf's format: a control byte below 32
// starts a literal run of control + 1 bytes, any other a back reference of (control >> 5) + 2 bytes,
// 7 meaning one more length byte, at an offset of ((control & 31) << 8) + the next byte + 1) that
// must unpack to exactly `out_size` bytes; "" when it does, else what is wrong and where.
std::string LzfError(const std::vector<unsigned char>& in, std::size_t out_size) {
  std::size_t ip = 0, op = 0;
  while (ip < in.size()) {
    const std::size_t at = ip;
    const unsigned ctrl = in[ip++];
    std::size_t len;
    if (ctrl < 32) {
      len = ctrl + 1;
      if (ip + len > in.size()) return "a literal run at byte " + std::to_string(at) + " runs past the data's end";
      ip += len;
    } else {
      len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in.size()) return "a back reference at byte " + std::to_string(at) + " is cut off";
        len += in[ip++];
      }
      if (ip >= in.size()) return "a back reference at byte " + std::to_string(at) + " is cut off";
      const std::size_t offset = ((ctrl & 31u) << 8) + in[ip++] + 1;
      len += 2;
      if (offset > op) return "a back reference at byte " + std::to_string(at) + " points before the data's start";
    }
    if (op + len > out_size)
      return "it unpacks to more than the " + std::to_string(out_size) + " bytes its size header gives";
    op += len;
  }
  if (op != out_size) return "it unpacks to " + std::to_string(op) + " bytes, not the " + std::to_string(out_size) + " its size header gives";
  return "";
}

// A VIEWPOINT quaternion's norm may differ from 1 by this (six printed digits, as PCL writes them, and
// tools that round further).
constexpr double kMaxQuaternionNormError = 1e-3;

// A VIEWPOINT's seven numbers: a position within kMaxCoordinateM of the origin and a quaternion
// w x y z of about unit length.
Status CheckViewpoint(const fs::path& path, const std::string& numbers) {
  auto Trimmed = [](const std::string& t) {
    const auto b = t.find_first_not_of(" \t\r"), e = t.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
  };
  std::vector<double> v;
  std::istringstream in(numbers);
  for (std::string word; in >> word;) {
    char* end = nullptr;
    v.push_back(std::strtod(word.c_str(), &end));
    if (*end != '\0') v.back() = std::nan("");
  }
  const bool ok = v.size() == 7 && std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }) &&
                  std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])}) <= kMaxCoordinateM &&
                  std::abs(std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]) - 1.0) < kMaxQuaternionNormError;
  if (ok) return Status::Ok();
  return Status::Fail(Quote(path) + ": VIEWPOINT must be a position within " + std::to_string(static_cast<int>(kMaxCoordinateM)) +
                      " m of the origin and a unit quaternion (w x y z), got '" + Trimmed(numbers) + "'");
}

// A PCD header line's tokens, split as PCL 1.13 splits them (at spaces, tabs and carriage returns).
std::vector<std::string> PcdTokens(const std::string& line) {
  std::vector<std::string> tokens;
  std::size_t i = 0;
  while (true) {
    i = line.find_first_not_of(" \t\r", i);
    if (i == std::string::npos) return tokens;
    const std::size_t end = std::min(line.find_first_of(" \t\r", i), line.size());
    tokens.push_back(line.substr(i, end - i));
    i = end;
  }
}

// A header count: decimal digits only, at most `max`.
std::optional<std::uint64_t> HeaderCount(const std::string& text, std::uint64_t max) {
  if (text.empty() || text.size() > 19 || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  const std::uint64_t v = std::stoull(text);
  return v <= max ? std::optional<std::uint64_t>(v) : std::nullopt;
}

// PCL 1.13 trusts a PCD header: a SIZE line before FIELDS crashes its reader, a POINTS count beyond
// the data makes it allocate for points that are not there (both found by fuzz_pcd). So the header
// is checked first: the lines PCL reads, each once, SIZE/TYPE/COUNT after FIELDS with one entry per
// field, sizes that fit their types (PCL 1.13: F 4 or 8, I and U 1, 2 or 4), WIDTH x HEIGHT =
// POINTS, a VIEWPOINT of a position and a unit quaternion (PCL leaves the pose undefined when a
// number does not parse), and data that can hold the points.
// Returns the number of header lines when the data is ascii (the line of point i is that + i + 1),
// else 0.
Result<std::size_t> CheckPcdBody(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::size_t header_lines = 0;
  const auto fail = [&](const std::string& what) { return Status::Fail(Quote(path) + ": " + what); };
  static const std::set<std::string> kKeys = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                              "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  while (!header.count("DATA") && std::getline(f, line)) {
    ++header_lines;
    const std::vector<std::string> tokens = PcdTokens(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string& key = tokens[0];
    if (!kKeys.count(key))
      return fail("not a PCD file (header line '" + key.substr(0, 20) + "' is none of " + "VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA)");
    if (header.count(key)) return fail("corrupt PCD header: " + key + " given twice");
    if ((key == "SIZE" || key == "TYPE" || key == "COUNT") && !header.count("FIELDS"))
      return fail("corrupt PCD header: " + key + " before FIELDS");
    header[key].assign(tokens.begin() + 1, tokens.end());
  }
  if (!header.count("DATA")) return fail("not a PCD file (no DATA line in the header)");
  // PCL reads on past DATA while lines are empty, comments or start with a header keyword: data
  // whose first line reads as one would redefine the header under PCL's feet (fuzz_pcd: binary data
  // starting 'COLUMNS' made it use freed memory).
  const std::streamoff data_start = f.tellg();
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> tokens = PcdTokens(line);
    const std::string first = tokens.empty() ? "" : tokens[0];
    for (const char* k : {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"})
      if (first.rfind(k, 0) == 0) return fail(std::string("corrupt PCD: the data after the header begins with '") + k + "', a header keyword");
    break;
  }
  f.clear();
  f.seekg(data_start);
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!header.count(k)) return fail(std::string("corrupt PCD header: no ") + k + " line");
  const std::size_t n = header["FIELDS"].size();
  if (n == 0) return fail("corrupt PCD header: FIELDS names no field");
  if (!header.count("COUNT")) header["COUNT"].assign(n, "1");
  for (const char* k : {"SIZE", "TYPE", "COUNT"})
    if (header[k].size() != n)
      return fail("corrupt PCD header: " + std::to_string(header[k].size()) + " " + k + " entries for " + std::to_string(n) + " FIELDS");
  // At most 2^16 values of a field and 1 MiB per point: far beyond any point type.
  constexpr std::uint64_t kMaxCount = 1u << 16, kMaxPointBytes = 1u << 20;
  std::uint64_t point_bytes = 0, values_per_point = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& type = header["TYPE"][i];
    const auto size = HeaderCount(header["SIZE"][i], 8);
    const auto count = HeaderCount(header["COUNT"][i], kMaxCount);
    const bool fits = size && (type == "F" ? (*size == 4 || *size == 8)
                                          : (type == "I" || type == "U") && (*size == 1 || *size == 2 || *size == 4));
    if (!fits || !count || *count == 0)
      return fail("corrupt PCD header: field '" + header["FIELDS"][i].substr(0, 20) + "' has SIZE " + header["SIZE"][i].substr(0, 20) +
                  ", TYPE " + type.substr(0, 20) + ", COUNT " + header["COUNT"][i].substr(0, 20));
    point_bytes += *size * *count;
    values_per_point += *count;
  }
  if (point_bytes > kMaxPointBytes) return fail("corrupt PCD header: " + std::to_string(point_bytes) + " bytes per point");
  std::uint64_t dims[3];
  const char* dim_keys[3] = {"WIDTH", "HEIGHT", "POINTS"};
  for (int k = 0; k < 3; ++k) {
    const auto& v = header[dim_keys[k]];
    const auto d = v.size() == 1 ? HeaderCount(v[0], 0xffffffffu) : std::nullopt;
    if (!d) return fail(std::string("corrupt PCD header: ") + dim_keys[k] + " is not a count up to 4294967295");
    dims[k] = *d;
  }
  if (dims[0] * dims[1] != dims[2])
    return fail("corrupt PCD header: WIDTH " + std::to_string(dims[0]) + " x HEIGHT " + std::to_string(dims[1]) +
                " is not POINTS " + std::to_string(dims[2]));
  if (header.count("VIEWPOINT")) {
    std::string numbers;
    for (const std::string& t : header["VIEWPOINT"]) numbers += " " + t;
    if (Status v = CheckViewpoint(path, numbers); !v) return v;
  }
  const std::uint64_t points = dims[2];
  const std::string data_kind = header["DATA"].empty() ? "" : header["DATA"][0];
  const std::streamoff body_start = f.tellg();
  f.seekg(0, std::ios::end);
  const std::streamoff body = f.tellg() - body_start;
  if (data_kind == "ascii") {
    // Each value takes at least a digit and a separator (the last one's may be missing).
    if (points * values_per_point * 2 > static_cast<std::uint64_t>(body) + 1)
      return fail("truncated PCD: header says " + std::to_string(points) + " points of " + std::to_string(values_per_point) +
                  " values but the ascii data holds " + std::to_string(body) + " bytes");
  } else if (data_kind == "binary") {
    if (static_cast<std::size_t>(body) < points * point_bytes)
      return Status::Fail(Quote(path) + ": truncated PCD: header says " + std::to_string(points) + " points (" +
                          std::to_string(points * point_bytes) + " bytes) but the binary data holds " +
                          std::to_string(body) + " bytes");
  } else if (data_kind == "binary_compressed") {
    if (body < 8) return Status::Fail(Quote(path) + ": truncated PCD: binary_compressed data missing its size header");
    f.seekg(body_start);
    std::uint32_t compressed = 0;
    f.read(reinterpret_cast<char*>(&compressed), 4);
    std::uint32_t unpacked = 0;
    f.read(reinterpret_cast<char*>(&unpacked), 4);
    if (static_cast<std::uint64_t>(body) < 8ull + compressed)
      return Status::Fail(Quote(path) + ": truncated PCD: compressed data is " + std::to_string(compressed) +
                          " bytes but only " + std::to_string(body - 8) + " are present");
    if (unpacked != points * point_bytes)
      return Status::Fail(Quote(path) + ": corrupt PCD: binary_compressed data unpacks to " + std::to_string(unpacked) +
                          " bytes, but the header's " + std::to_string(points) + " points of " + std::to_string(point_bytes) +
                          " bytes need " + std::to_string(points * point_bytes));
    std::vector<unsigned char> packed(compressed);
    f.read(reinterpret_cast<char*>(packed.data()), static_cast<std::streamsize>(compressed));
    if (const std::string e = LzfError(packed, unpacked); !e.empty())
      return Status::Fail(Quote(path) + ": corrupt PCD: binary_compressed data: " + e);
  } else if (data_kind != "ascii") {
    return Status::Fail(Quote(path) + ": unknown PCD DATA type '" + data_kind.substr(0, 20) + "'");
  }
  return data_kind == "ascii" ? header_lines : std::size_t{0};
}

// Where point i of a PCD is, for a message: its index, its pixel when organized, its line when ascii.
std::string PointPlace(std::size_t i, const pcl::PCLPointCloud2& c2, std::size_t ascii_header_lines) {
  std::string s = "point " + std::to_string(i);
  if (c2.height > 1) s += " (row " + std::to_string(i / c2.width) + ", column " + std::to_string(i % c2.width) + ")";
  if (ascii_header_lines > 0) s += " at line " + std::to_string(ascii_header_lines + i + 1);
  return s;
}

// A coordinate of a scan: finite and within kMaxCoordinateM of the origin, or NaN (no return).
bool CoordinateOk(double v) { return std::isnan(v) || std::abs(v) <= kMaxCoordinateM; }

// A normal's component: within [-1, 1] up to float rounding (and the slack of tools that write
// normals unnormalized to a few parts in a thousand).
constexpr double kMaxNormalComponent = 1.01;

// An index field's value (label, view, part): a whole number that fits an unsigned 32-bit integer.
bool IndexOk(double v) { return v >= 0 && v <= 4294967295.0 && v == std::floor(v); }
// PCL 1.13 prints VIEWPOINT with the stream's default 6 significant digits (2 um at 1 m, 20 um at
// 10 m); rewrite that header line with full float precision.
Status RewriteViewpoint(const fs::path& file, const Pose& X_WS) {
  std::string data;
  {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    data = ss.str();
  }
  const std::size_t begin = data.find("\nVIEWPOINT ");
  const std::size_t end = begin == std::string::npos ? begin : data.find('\n', begin + 1);
  if (end == std::string::npos) return Status::Fail(Quote(file) + ": PCL wrote no VIEWPOINT line");
  const Eigen::Quaterniond q(X_WS.linear());
  const Eigen::Vector3d t = X_WS.translation();
  char line[256];
  std::snprintf(line, sizeof(line), "\nVIEWPOINT %.9g %.9g %.9g %.9g %.9g %.9g %.9g", t.x(), t.y(), t.z(), q.w(), q.x(),
                q.y(), q.z());
  data.replace(begin, end - begin, line);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << data;
  out.close();
  return out ? Status::Ok() : Status::Fail(Quote(file) + ": write failed");
}
}  // namespace

void SilencePclConsole() {
  static std::once_flag once;
  std::call_once(once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
}

Result<PointCloud> ReadPcd(const fs::path& path) {
  if (Status s = CheckDataFile(path); !s) return s;
  const Result<std::size_t> ascii_header_lines = CheckPcdBody(path);
  if (!ascii_header_lines.ok()) return ascii_header_lines.status();
  pcl::PCLPointCloud2 c2;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  int rc;
  try {
    SilencePclConsole();
    rc = reader.read(path.string(), c2, origin, orientation, version);
  } catch (const std::exception& e) {
    return Status::Fail(Quote(path) + ": cannot parse PCD: " + e.what());
  }
  if (rc < 0) return Status::Fail(Quote(path) + ": cannot parse PCD (PCL reader error " + std::to_string(rc) + ")");
  std::map<std::string, const pcl::PCLPointField*> fields;
  for (const auto& f : c2.fields) fields[f.name] = &f;
  for (const char* k : {"x", "y", "z"}) {
    if (!fields.count(k)) return Status::Fail(Quote(path) + ": PCD has no field '" + k + "'");
    const std::uint8_t t = fields[k]->datatype;
    if (t != pcl::PCLPointField::FLOAT32 && t != pcl::PCLPointField::FLOAT64)
      return Status::Fail(Quote(path) + ": PCD field '" + k + "' is of type " + FieldTypeName(t) +
                          "; coordinates must be floating point (TYPE F, SIZE 4 or 8)");
  }
  const std::size_t n = static_cast<std::size_t>(c2.width) * c2.height;
  if (c2.data.size() < n * c2.point_step)
    return Status::Fail(Quote(path) + ": truncated PCD: " + std::to_string(c2.data.size()) + " bytes for " +
                        std::to_string(n) + " points");
  PointCloud cloud;
  cloud.width = static_cast<int>(c2.width);
  cloud.height = static_cast<int>(c2.height);
  cloud.xyz.resize(3, static_cast<Eigen::Index>(n));
  const bool has_label = fields.count("label") > 0, has_view = fields.count("view") > 0,
             has_part = fields.count("part") > 0;
  const bool has_normals = fields.count("normal_x") && fields.count("normal_y") && fields.count("normal_z");
  if (has_label) cloud.label.resize(n);
  if (has_view) cloud.view.resize(n);
  if (has_part) cloud.part.resize(n);
  if (has_normals) cloud.normals.resize(3, static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* pt = c2.data.data() + i * c2.point_step;
    auto get = [&](const char* name) {
      const auto* f = fields.at(name);
      return FieldValue(pt + f->offset, f->datatype);
    };
    auto bad = [&](const char* name, double v, const std::string& rule) {
      std::ostringstream value;
      value << v;
      return Status::Fail(Quote(path) + ": " + PointPlace(i, c2, ascii_header_lines.value()) + ": " + name + " = " +
                          value.str() + "; " + rule);
    };
    const auto col = static_cast<Eigen::Index>(i);
    for (int k = 0; k < 3; ++k) {
      const char* name = k == 0 ? "x" : k == 1 ? "y" : "z";
      const double v = get(name);
      if (!CoordinateOk(v))
        return bad(name, v, "a coordinate must be finite and within " + std::to_string(static_cast<int>(kMaxCoordinateM)) +
                                " m of the origin, or NaN for no return");
      cloud.xyz(k, col) = static_cast<float>(v);
    }
    if (has_label) {  // a label that is no index (NaN, negative: some tools' "none") is none
      const double l = get("label");
      cloud.label[i] = IndexOk(l) ? static_cast<std::uint32_t>(l) : kLabelNone;
    }
    for (auto [has, name, out] : {std::tuple{has_view, "view", &cloud.view}, std::tuple{has_part, "part", &cloud.part}}) {
      if (!has) continue;
      const double v = get(name);
      if (!IndexOk(v)) return bad(name, v, std::string("a ") + name + " must be a whole number from 0 to 4294967295");
      (*out)[i] = static_cast<std::uint32_t>(v);
    }
    if (has_normals)
      for (int k = 0; k < 3; ++k) {
        const char* name = k == 0 ? "normal_x" : k == 1 ? "normal_y" : "normal_z";
        const double v = get(name);
        if (std::abs(v) > kMaxNormalComponent) return bad(name, v, "a normal's component must be within [-1, 1], or NaN");
        cloud.normals(k, col) = static_cast<float>(v);
      }
  }
  cloud.X_WS = Pose::Identity();
  cloud.X_WS.linear() = orientation.cast<double>().normalized().toRotationMatrix();
  cloud.X_WS.translation() = origin.head<3>().cast<double>();
  return cloud;
}

Status WritePcd(const fs::path& path, const PointCloud& cloud, PcdEncoding encoding) {
  cloud.CheckConsistent();
  pcl::PCLPointCloud2 c2;
  c2.width = static_cast<std::uint32_t>(cloud.width);
  c2.height = static_cast<std::uint32_t>(cloud.height);
  std::uint32_t offset = 0;
  auto add = [&](const char* name, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    c2.fields.push_back(f);
    offset += 4;
  };
  for (const char* k : {"x", "y", "z"}) add(k, pcl::PCLPointField::FLOAT32);
  const bool has_label = cloud.has_labels(), has_view = cloud.view.size() == cloud.size(),
             has_part = cloud.part.size() == cloud.size(), has_normals = cloud.has_normals();
  if (has_label) add("label", pcl::PCLPointField::UINT32);
  if (has_view) add("view", pcl::PCLPointField::UINT32);
  if (has_part) add("part", pcl::PCLPointField::UINT32);
  if (has_normals)
    for (const char* k : {"normal_x", "normal_y", "normal_z"}) add(k, pcl::PCLPointField::FLOAT32);
  c2.point_step = offset;
  c2.row_step = c2.point_step * c2.width;
  c2.is_dense = true;
  const std::size_t n = cloud.size();
  c2.data.resize(n * c2.point_step);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* pt = c2.data.data() + i * c2.point_step;
    const auto col = static_cast<Eigen::Index>(i);
    std::memcpy(pt, cloud.xyz.col(col).data(), 12);
    if (!cloud.valid(i)) c2.is_dense = false;
    std::size_t o = 12;
    if (has_label) { std::memcpy(pt + o, &cloud.label[i], 4); o += 4; }
    if (has_view) { std::memcpy(pt + o, &cloud.view[i], 4); o += 4; }
    if (has_part) { std::memcpy(pt + o, &cloud.part[i], 4); o += 4; }
    if (has_normals) std::memcpy(pt + o, cloud.normals.col(col).data(), 12);
  }
  Eigen::Vector4f origin;
  origin << cloud.X_WS.translation().cast<float>(), 0.0f;
  const Eigen::Quaternionf orientation(cloud.X_WS.linear().cast<float>());
  if (n == 0) encoding = PcdEncoding::kAscii;  // PCL's binary writers fill an empty cloud's body with a page of zeros
  return WriteAtomically(path, [&](const fs::path& tmp) {
    SilencePclConsole();
    pcl::PCDWriter writer;
    int rc;
    switch (encoding) {
      case PcdEncoding::kAscii: rc = writer.writeASCII(tmp.string(), c2, origin, orientation, 8); break;
      case PcdEncoding::kBinary: rc = writer.writeBinary(tmp.string(), c2, origin, orientation); break;
      default: rc = writer.writeBinaryCompressed(tmp.string(), c2, origin, orientation); break;
    }
    if (rc < 0) return Status::Fail(Quote(path) + ": PCL could not write the PCD (error " + std::to_string(rc) + ")");
    return RewriteViewpoint(tmp, cloud.X_WS);
  });
}

// ------------------------------------------------------------------------------------------ meshes
namespace {

std::string Ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

TriangleMesh FromLists(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3i>& f) {
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = v[i];
  m.faces.resize(3, static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) m.faces.col(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

void Fan(const std::vector<int>& poly, std::vector<Eigen::Vector3i>& faces) {
  for (std::size_t k = 1; k + 1 < poly.size(); ++k) faces.emplace_back(poly[0], poly[k], poly[k + 1]);
}

Result<TriangleMesh> ReadObj(const fs::path& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> faces;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      if (!(ss >> p.x() >> p.y() >> p.z()))
        return Status::Fail(Quote(path) + ":" + std::to_string(lineno) + ": vertex needs three numbers");
      v.push_back(p);
    } else if (tag == "f") {
      std::vector<int> poly;
      std::string tok;
      while (ss >> tok) {
        int idx = 0;
        try {
          idx = std::stoi(tok.substr(0, tok.find('/')));
        } catch (const std::exception&) {
          return Status::Fail(Quote(path) + ":" + std::to_string(lineno) + ": bad face index '" + tok + "'");
        }
        idx = idx < 0 ? static_cast<int>(v.size()) + idx : idx - 1;
        if (idx < 0 || idx >= static_cast<int>(v.size()))
          return Status::Fail(Quote(path) + ":" + std::to_string(lineno) + ": face index '" + tok + "' out of range");
        poly.push_back(idx);
      }
      if (poly.size() < 3) return Status::Fail(Quote(path) + ":" + std::to_string(lineno) + ": face with fewer than 3 vertices");
      Fan(poly, faces);
    }
  }
  if (faces.empty()) return Status::Fail(Quote(path) + ": OBJ has no faces");
  return FromLists(v, faces);
}

Result<TriangleMesh> ReadPly(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line, format;
  struct Prop { std::string type, count_type; bool list = false; };
  struct Element { std::string name; std::size_t count = 0; std::vector<std::pair<std::string, Prop>> props; };
  std::vector<Element> elements;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) return Status::Fail(Quote(path) + ": not a PLY file (no 'ply' magic)");
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "format") ss >> format;
    else if (key == "element") { Element e; ss >> e.name >> e.count; elements.push_back(e); }
    else if (key == "property") {
      if (elements.empty()) return Status::Fail(Quote(path) + ": PLY property before any element");
      Prop p; std::string a, name;
      ss >> a;
      if (a == "list") { p.list = true; ss >> p.count_type >> p.type >> name; } else { p.type = a; ss >> name; }
      elements.back().props.emplace_back(name, p);
    } else if (key == "end_header") break;
  }
  if (format != "ascii" && format != "binary_little_endian")
    return Status::Fail(Quote(path) + ": unsupported PLY format '" + format + "'");
  const bool ascii = format == "ascii";
  auto type_size = [](const std::string& t) -> std::size_t {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "double" || t == "float64") return 8;
    return 4;
  };
  // The header's counts must fit the data that follows it (each value takes at least its size in
  // binary, a digit and a separator in ASCII), so that a lying count (fuzz_ply) cannot make us loop
  // or allocate for values that are not there.
  const std::streamoff header_end = in.tellg();
  in.seekg(0, std::ios::end);
  const auto data_bytes = static_cast<std::uint64_t>(std::max<std::streamoff>(0, in.tellg() - header_end));
  in.seekg(header_end);
  for (const auto& e : elements) {
    std::uint64_t min_bytes = 0;
    for (const auto& [name, prop] : e.props) min_bytes += ascii ? 2 : type_size(prop.list ? prop.count_type : prop.type);
    if (e.count > 0 && (min_bytes == 0 || e.count > data_bytes / min_bytes))
      return Status::Fail(Quote(path) + ": PLY header declares " + std::to_string(e.count) + " '" + e.name +
                          "' elements, more than its " + std::to_string(data_bytes) + " bytes of data hold");
  }
  auto read_value = [&](const std::string& t, double& out) -> bool {
    if (ascii) return static_cast<bool>(in >> out);
    std::array<std::uint8_t, 8> b{};
    if (!in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(type_size(t)))) return false;
    if (t == "char" || t == "int8") out = static_cast<std::int8_t>(b[0]);
    else if (t == "uchar" || t == "uint8") out = b[0];
    else if (t == "short" || t == "int16") { std::int16_t v; std::memcpy(&v, b.data(), 2); out = v; }
    else if (t == "ushort" || t == "uint16") { std::uint16_t v; std::memcpy(&v, b.data(), 2); out = v; }
    else if (t == "int" || t == "int32") { std::int32_t v; std::memcpy(&v, b.data(), 4); out = v; }
    else if (t == "uint" || t == "uint32") { std::uint32_t v; std::memcpy(&v, b.data(), 4); out = v; }
    else if (t == "float" || t == "float32") { float v; std::memcpy(&v, b.data(), 4); out = v; }
    else { double v; std::memcpy(&v, b.data(), 8); out = v; }
    return true;
  };
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> faces;
  for (const auto& e : elements) {
    for (std::size_t i = 0; i < e.count; ++i) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (const auto& [name, prop] : e.props) {
        double val;
        if (prop.list) {
          if (!read_value(prop.count_type, val))
            return Status::Fail(Quote(path) + ": truncated PLY in element '" + e.name + "' " + std::to_string(i));
          // A list longer than the data, or an entry that is not an int, is refused before it is used.
          if (!(val >= 0 && val == std::floor(val) && val <= static_cast<double>(data_bytes)))
            return Status::Fail(Quote(path) + ": PLY element '" + e.name + "' " + std::to_string(i) +
                                " has a list of length " + std::to_string(val));
          std::vector<int> poly(static_cast<std::size_t>(val));
          for (auto& idx : poly) {
            if (!read_value(prop.type, val))
              return Status::Fail(Quote(path) + ": truncated PLY in element '" + e.name + "' " + std::to_string(i));
            if (!(val >= std::numeric_limits<int>::min() && val <= std::numeric_limits<int>::max()))
              return Status::Fail(Quote(path) + ": PLY element '" + e.name + "' " + std::to_string(i) +
                                  " has list entry " + std::to_string(val) + ", not an index");
            idx = static_cast<int>(val);
          }
          if (e.name == "face" && (name == "vertex_indices" || name == "vertex_index")) {
            for (int idx : poly)
              if (idx < 0 || idx >= static_cast<int>(v.size()))
                return Status::Fail(Quote(path) + ": face " + std::to_string(i) + " has vertex index " +
                                    std::to_string(idx) + " out of range");
            Fan(poly, faces);
          }
        } else {
          if (!read_value(prop.type, val))
            return Status::Fail(Quote(path) + ": truncated PLY in element '" + e.name + "' " + std::to_string(i));
          if (e.name == "vertex") {
            if (name == "x") p.x() = val;
            if (name == "y") p.y() = val;
            if (name == "z") p.z() = val;
          }
        }
      }
      if (e.name == "vertex") v.push_back(p);
    }
  }
  if (faces.empty()) return Status::Fail(Quote(path) + ": PLY has no faces");
  return FromLists(v, faces);
}

Result<TriangleMesh> ReadStl(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(5, '\0');
  in.read(head.data(), 5);
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> faces;
  const auto file_size = fs::file_size(path);
  in.seekg(80);
  std::uint32_t nf = 0;
  in.read(reinterpret_cast<char*>(&nf), 4);
  if (head != "solid" || file_size == 84ull + 50ull * nf) {
    if (file_size < 84ull + 50ull * nf)
      return Status::Fail(Quote(path) + ": truncated binary STL (" + std::to_string(nf) + " facets declared)");
    for (std::uint32_t f = 0; f < nf; ++f) {
      float buf[12];
      in.read(reinterpret_cast<char*>(buf), 48);
      in.ignore(2);
      for (int k = 0; k < 3; ++k) v.emplace_back(buf[3 + 3 * k], buf[4 + 3 * k], buf[5 + 3 * k]);
      const int b = static_cast<int>(v.size()) - 3;
      faces.emplace_back(b, b + 1, b + 2);
    }
  } else {
    in.clear();  // reading the binary facet count may have hit the end of a short text file
    in.seekg(0);
    std::string tok;
    while (in >> tok) {
      if (tok == "vertex") { Eigen::Vector3d p; in >> p.x() >> p.y() >> p.z(); v.push_back(p); }
      if (tok == "endfacet") {
        // Each facet brings exactly its 3 vertices (fuzz_stl found an `endfacet` with none before it).
        if (v.size() != 3 * (faces.size() + 1))
          return Status::Fail(Quote(path) + ": ASCII STL facet " + std::to_string(faces.size() + 1) + " without 3 vertices");
        const int b = static_cast<int>(v.size()) - 3;
        faces.emplace_back(b, b + 1, b + 2);
      }
    }
  }
  if (faces.empty()) return Status::Fail(Quote(path) + ": STL has no facets");
  // STL repeats each vertex in every facet: vertices at one position become one, as MeshLab's
  // import does, so a closed surface reads as closed (TriangleMesh::IsWatertight).
  std::map<std::array<double, 3>, int> index;
  std::vector<Eigen::Vector3d> welded;
  std::vector<int> to(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto [it, added] = index.try_emplace({v[i].x(), v[i].y(), v[i].z()}, static_cast<int>(welded.size()));
    if (added) welded.push_back(v[i]);
    to[i] = it->second;
  }
  for (Eigen::Vector3i& f : faces) f = Eigen::Vector3i(to[static_cast<std::size_t>(f[0])], to[static_cast<std::size_t>(f[1])], to[static_cast<std::size_t>(f[2])]);
  return FromLists(welded, faces);
}

}  // namespace

Result<TriangleMesh> ReadMesh(const fs::path& path) {
  if (Status s = CheckDataFile(path); !s) return s;
  const std::string ext = Ext(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".stl")
    return Status::Fail(Quote(path) + ": unknown mesh extension '" + ext + "' (expected .ply, .obj or .stl)");
  Result<TriangleMesh> mesh = ext == ".obj" ? ReadObj(path) : ext == ".ply" ? ReadPly(path) : ReadStl(path);
  if (!mesh.ok()) return mesh;
  const Eigen::Matrix3Xd& v = mesh.value().vertices;
  for (Eigen::Index i = 0; i < v.cols(); ++i)
    if (!v.col(i).allFinite() || v.col(i).cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      std::ostringstream p;
      p << v(0, i) << ", " << v(1, i) << ", " << v(2, i);
      return Status::Fail(Quote(path) + ": vertex " + std::to_string(i) + " is (" + p.str() +
                          "); a vertex must be finite and within " + std::to_string(static_cast<int>(kMaxCoordinateM)) +
                          " m of the origin");
    }
  return mesh;
}

Status WriteMesh(const fs::path& path, const TriangleMesh& mesh) {
  mesh.CheckConsistent();
  const std::string ext = Ext(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".stl")
    return Status::Fail(Quote(path) + ": unknown mesh extension '" + ext + "' (expected .ply, .obj or .stl)");
  return WriteAtomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (ext == ".ply") {
      out << "ply\nformat binary_little_endian 1.0\ncomment scan2grasp, metres, world frame\nelement vertex "
          << mesh.num_vertices() << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
          << mesh.num_faces() << "\nproperty list uchar int vertex_indices\nend_header\n";
      for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
        const Eigen::Vector3f p = mesh.vertices.col(i).cast<float>();
        out.write(reinterpret_cast<const char*>(p.data()), 12);
      }
      for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
        const std::uint8_t three = 3;
        out.write(reinterpret_cast<const char*>(&three), 1);
        out.write(reinterpret_cast<const char*>(mesh.faces.col(f).data()), 12);
      }
    } else if (ext == ".obj") {
      out << "# scan2grasp, metres, world frame\n";
      out.precision(9);
      for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i)
        out << "v " << mesh.vertices(0, i) << ' ' << mesh.vertices(1, i) << ' ' << mesh.vertices(2, i) << '\n';
      for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f)
        out << "f " << mesh.faces(0, f) + 1 << ' ' << mesh.faces(1, f) + 1 << ' ' << mesh.faces(2, f) + 1 << '\n';
    } else {
      char header[80] = "scan2grasp binary STL, metres";
      out.write(header, 80);
      const auto nf = static_cast<std::uint32_t>(mesh.num_faces());
      out.write(reinterpret_cast<const char*>(&nf), 4);
      for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
        const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)), b = mesh.vertices.col(mesh.faces(1, f)),
                              c = mesh.vertices.col(mesh.faces(2, f));
        Eigen::Vector3d n = (b - a).cross(c - a);
        if (n.norm() > 0) n.normalize();
        for (const Eigen::Vector3d& q : {n, a, b, c}) {
          const Eigen::Vector3f qf = q.cast<float>();
          out.write(reinterpret_cast<const char*>(qf.data()), 12);
        }
        const std::uint16_t attr = 0;
        out.write(reinterpret_cast<const char*>(&attr), 2);
      }
    }
    out.close();
    return out ? Status::Ok() : Status::Fail(Quote(path) + ": write failed");
  });
}

Status WriteAtomically(const fs::path& target, const std::function<Status(const fs::path& tmp)>& write) {
  std::error_code ec;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) return Status::Fail(Quote(target) + ": folder " + Quote(dir) + " does not exist");
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()));
  Status s;
  try {
    s = write(tmp);
  } catch (const std::exception& e) {
    s = Status::Fail(Quote(target) + ": " + e.what());
  }
  if (s.ok()) {
    fs::rename(tmp, target, ec);
    if (ec) s = Status::Fail(Quote(target) + ": cannot rename temporary file: " + ec.message());
  }
  if (!s.ok()) fs::remove(tmp, ec);
  return s;
}

Status WriteTextFile(const fs::path& path, const std::string& text) {
  return WriteAtomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return out ? Status::Ok() : Status::Fail(Quote(path) + ": write failed");
  });
}

Result<std::string> ReadTextFile(const fs::path& path) {
  if (Status s = CheckReadable(path); !s) return s;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace s2g::core
