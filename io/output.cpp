// Atomic file writes, CSV tables and the .pvd series. The .vtu files are in vtu.cpp.
#include "io/output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace sph::io {
namespace {

std::string reason(int err) { return std::strerror(err); }

}  // namespace

void ensure_writable_dir(const std::filesystem::path& dir0) {
  const std::filesystem::path dir = dir0.empty() ? std::filesystem::path(".") : dir0;
  auto fail = [&](const std::string& why) {
    throw IoError(fmt::format("output folder '{}': {}", dir.string(), why));
  };
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw IoError(fmt::format("output folder '{}' is a file, not a folder", dir.string()));
  std::filesystem::create_directories(dir, ec);
  if (ec) fail(ec.message());
  if (!std::filesystem::is_directory(dir, ec)) fail("not a directory");
  const std::filesystem::path probe = dir / fmt::format(".sph-write-test.{}", ::getpid());
  const int fd = ::open(probe.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
  if (fd < 0) fail(reason(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

void write_atomic(const std::filesystem::path& target,
                  const std::function<void(const std::filesystem::path& tmp)>& write) {
  const std::filesystem::path tmp =
      target.parent_path() / fmt::format(".{}.tmp.{}", target.filename().string(), ::getpid());
  std::error_code ec;
  try {
    write(tmp);
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
  if (!std::filesystem::exists(tmp, ec)) {
    throw IoError(fmt::format("cannot write '{}': the writer produced no file", target.string()));
  }
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::error_code ec2;
    std::filesystem::remove(tmp, ec2);
    throw IoError(fmt::format("cannot write '{}': {}", target.string(), ec.message()));
  }
}

void write_text_atomic(const std::filesystem::path& target, const std::string& text) {
  write_atomic(target, [&](const std::filesystem::path& tmp) {
    std::FILE* fp = std::fopen(tmp.c_str(), "wb");
    if (!fp) throw IoError(fmt::format("cannot write '{}': {}", target.string(), reason(errno)));
    const std::size_t n = std::fwrite(text.data(), 1, text.size(), fp);
    const int werr = n == text.size() ? 0 : errno;
    const int cerr = std::fclose(fp) == 0 ? 0 : errno;
    if (werr || cerr) {
      throw IoError(
          fmt::format("cannot write '{}': {}", target.string(), reason(werr ? werr : cerr)));
    }
  });
}

// ---------------------------------------------------------------------------------------------
// .pvd

PvdSeries::PvdSeries(std::filesystem::path file) : file_(std::move(file)) {}

namespace {

std::string xml_attr(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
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
        out += c;
    }
  }
  return out;
}

}  // namespace

std::vector<std::pair<double, std::string>> read_pvd(const std::filesystem::path& file) {
  std::vector<std::pair<double, std::string>> entries;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return entries;
  std::ifstream in(file);
  if (!in) throw IoError(fmt::format("cannot read '{}': {}", file.string(), std::strerror(errno)));
  // One <DataSet timestep="..." ... file="..."/> per line, as PvdSeries writes them.
  std::string line;
  while (std::getline(in, line)) {
    const auto ts = line.find("timestep=\""), fl = line.find("file=\"");
    if (line.find("<DataSet") == std::string::npos || ts == std::string::npos ||
        fl == std::string::npos)
      continue;
    const auto ts_end = line.find('"', ts + 10), fl_end = line.find('"', fl + 6);
    if (ts_end == std::string::npos || fl_end == std::string::npos) continue;
    entries.emplace_back(std::strtod(line.substr(ts + 10, ts_end - ts - 10).c_str(), nullptr),
                         line.substr(fl + 6, fl_end - fl - 6));
  }
  return entries;
}

void PvdSeries::keep_existing_up_to(double time) {
  entries_.clear();
  for (auto& e : read_pvd(file_))
    if (e.first <= time * (1 + 1e-12) + 1e-300) entries_.push_back(std::move(e));
}

void PvdSeries::add(double time, const std::string& vtu_filename) {
  entries_.emplace_back(time, vtu_filename);
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& [t, f] : entries_) {
    xml += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t,
                       xml_attr(f));
  }
  xml += "  </Collection>\n</VTKFile>\n";
  write_text_atomic(file_, xml);
}

// ---------------------------------------------------------------------------------------------
// CSV

std::string format_csv_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // fmt's shortest round-trip form: "0.1", "42" for 42.0, "1e-05", "1e+20".
  return fmt::format("{}", v);
}

namespace {

std::string csv_line(const std::vector<double>& values) {
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += format_csv_number(values[i]);
  }
  line += '\n';
  return line;
}

std::string csv_header(const std::vector<std::string>& header) {
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i) line += ',';
    line += header[i];
  }
  line += '\n';
  return line;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  for (auto& c : cells) {
    const auto b = c.find_first_not_of(" \t");
    const auto e = c.find_last_not_of(" \t");
    c = b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
    if (c.size() >= 2 && c.front() == '"' && c.back() == '"') c = c.substr(1, c.size() - 2);
  }
  return cells;
}

}  // namespace

void write_csv(const std::filesystem::path& file, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& rows) {
  std::string text = csv_header(header);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != header.size()) {
      throw std::invalid_argument(fmt::format("write_csv '{}': row {} has {} values for {} columns",
                                              file.string(), r + 1, rows[r].size(), header.size()));
    }
    text += csv_line(rows[r]);
  }
  write_text_atomic(file, text);
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::map<std::string, double> read_summary(const std::filesystem::path& file) {
  std::map<std::string, double> m;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    const std::string v = line.substr(comma + 1);
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end != v.c_str()) m[line.substr(0, comma)] = x;
  }
  return m;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CsvTable read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError(fmt::format("cannot read '{}': {}", file.string(), reason(errno)));
  CsvTable t;
  std::string line;
  long lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
    std::vector<std::string> cells = split_csv(line);
    if (!have_header) {
      t.header = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != t.header.size()) {
      throw IoError(fmt::format("{}:{}: expected {} values, got {}", file.string(), lineno,
                                t.header.size(), cells.size()));
    }
    std::vector<double> row;
    row.reserve(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const char* s = cells[i].c_str();
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s, &end);
      if (cells[i].empty() || end != s + cells[i].size()) {
        throw IoError(fmt::format("{}:{}: column '{}': not a number: '{}'", file.string(), lineno,
                                  t.header[i], cells[i]));
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  if (in.bad()) throw IoError(fmt::format("cannot read '{}': {}", file.string(), reason(errno)));
  if (!have_header) throw IoError(fmt::format("cannot read '{}': empty file", file.string()));
  return t;
}

CsvLog::CsvLog(const std::filesystem::path& file, const std::vector<std::string>& header,
               bool append)
    : file_(file), columns_(header.size()) {
  const std::string head = csv_header(header);
  bool write_header = true;
  if (append) {
    std::ifstream in(file);
    std::string first;
    if (in && std::getline(in, first)) {
      if (first + "\n" != head) {
        throw IoError(fmt::format("cannot append to '{}': its header '{}' differs from '{}'",
                                  file.string(), first, head.substr(0, head.size() - 1)));
      }
      write_header = false;
    }
  }
  fp_ = std::fopen(file.c_str(), append ? "ab" : "wb");
  if (!fp_) throw IoError(fmt::format("cannot write '{}': {}", file.string(), reason(errno)));
  if (write_header) {
    if (std::fwrite(head.data(), 1, head.size(), fp_) != head.size() || std::fflush(fp_) != 0) {
      const int err = errno;
      std::fclose(fp_);
      fp_ = nullptr;
      throw IoError(fmt::format("cannot write '{}': {}", file.string(), reason(err)));
    }
  }
}

CsvLog::~CsvLog() {
  if (fp_) std::fclose(fp_);
}

void CsvLog::row(const std::vector<double>& values) {
  if (values.size() != columns_) {
    throw std::invalid_argument(fmt::format("CsvLog '{}': {} values for {} columns", file_.string(),
                                            values.size(), columns_));
  }
  const std::string line = csv_line(values);
  if (std::fwrite(line.data(), 1, line.size(), fp_) != line.size() || std::fflush(fp_) != 0) {
    throw IoError(fmt::format("cannot write '{}': {}", file_.string(), reason(errno)));
  }
}

}  // namespace sph::io
