// HDF5 checkpoints (layout in checkpoint.hpp), written atomically and validated on reading.
#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace sph::io {
namespace {

namespace fs = std::filesystem;

// An HDF5 identifier closed on scope exit.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { close(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), closer_(o.closer_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;

  bool ok() const { return id_ >= 0; }
  operator hid_t() const { return id_; }  // NOLINT(google-explicit-constructor)
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0) status = closer_(id_);
    id_ = -1;
    return status;
  }

 private:
  hid_t id_;
  Closer closer_;
};

// Silences HDF5's automatic error-stack printing for the scope, so only our message reaches the
// user; the stack is still recorded and its innermost entry is quoted in our messages.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

herr_t innermost_error(unsigned n, const H5E_error2_t* err, void* out) {
  if (n == 0 && err->desc != nullptr) *static_cast<std::string*>(out) = err->desc;
  return 0;
}

// " (HDF5: <innermost error>)" from the current error stack, or ""; clears the stack.
std::string hdf5_detail() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost_error, &desc);
  H5Eclear2(H5E_DEFAULT);
  return desc.empty() ? std::string() : fmt::format(" (HDF5: {})", desc);
}

Handle file_access() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (fapl.ok()) {
    H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    // Checkpoints are never shared while written (temp + rename), and locking fails on some
    // cluster file systems.
    H5Pset_file_locking(fapl, false, true);
  }
  return fapl;
}

// Variable-length UTF-8 string type (h5py reads it as str).
Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  if (t.ok()) {
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
  }
  return t;
}

// The first values of `v` (n of them) that are not finite, as a message, or "".
std::string non_finite(const char* what, const std::vector<double>& v, int per_particle) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      if (per_particle > 1) {
        return fmt::format("{} of particle {} (component {}) is {}", what,
                           i / static_cast<std::size_t>(per_particle),
                           i % static_cast<std::size_t>(per_particle), v[i]);
      }
      return fmt::format("{} of particle {} is {}", what, i, v[i]);
    }
  }
  return {};
}

// The HDF5 types of a field's scalar type: in the file (little-endian), in memory, and its class.
template <class T>
struct H5Types;
template <>
struct H5Types<double> {
  static hid_t file() { return H5T_IEEE_F64LE; }
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static constexpr H5T_class_t kClass = H5T_FLOAT;
};
template <>
struct H5Types<std::int32_t> {
  static hid_t file() { return H5T_STD_I32LE; }
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static constexpr H5T_class_t kClass = H5T_INTEGER;
};
template <>
struct H5Types<std::int64_t> {
  static hid_t file() { return H5T_STD_I64LE; }
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static constexpr H5T_class_t kClass = H5T_INTEGER;
};

// What is wrong with `c` as a checkpoint (shared by writer and reader), or "".
std::string inconsistency(const Checkpoint& c) {
  if (c.dimension < 1 || c.dimension > 3) {
    return fmt::format("dimension {} (must be 1, 2 or 3)", c.dimension);
  }
  const std::size_t n = c.size();
  std::string why;
  for_each_field(c, [&](const FieldInfo& f, const auto& v) {
    if (f.checkpoint == nullptr) return;  // a derived field
    const std::size_t want = n * static_cast<std::size_t>(f.components(c.dimension));
    if (why.empty() && v.size() != want) {
      why =
          fmt::format("{} has {} values, expected {} = {}", f.checkpoint, v.size(),
                      f.shape == FieldShape::Vector ? "particles x dimension" : "particles", want);
    }
  });
  if (!why.empty()) return why;
  if (!std::isfinite(c.time)) return fmt::format("time is {}", c.time);
  if (!std::isfinite(c.dt)) return fmt::format("dt is {}", c.dt);
  if (c.step < 0) return fmt::format("step is {} (must not be negative)", c.step);
  for_each_field(c, [&](const FieldInfo& f, const auto& v) {
    if constexpr (std::is_floating_point_v<typename std::decay_t<decltype(v)>::value_type>) {
      if (why.empty() && f.finite && f.checkpoint != nullptr)
        why = non_finite(f.checkpoint, v, f.components(c.dimension));
    }
  });
  return why;
}

// ---------------------------------------------------------------------------------------------
// Writing

class Writer {
 public:
  explicit Writer(const fs::path& target) : target_(target) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw IoError(
        fmt::format("cannot write checkpoint '{}': {}{}", target_.string(), why, hdf5_detail()));
  }

  void attr(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* value) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!space.ok() || !a.ok() || H5Awrite(a, mem_type, value) < 0 || a.close() < 0) {
      fail(fmt::format("cannot write attribute '{}'", name));
    }
  }
  void attr_string(hid_t loc, const char* name, const std::string& value) {
    Handle t = string_type();
    const char* p = value.c_str();
    attr(loc, name, t, t, &p);
  }
  void attr_double(hid_t loc, const char* name, double v) {
    attr(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
  }
  void attr_int64(hid_t loc, const char* name, std::int64_t v) {
    attr(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v);
  }
  void attr_int32(hid_t loc, const char* name, std::int32_t v) {
    attr(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT32, &v);
  }

  // A dataset of `dims` (empty: scalar); data holds the product of dims values (may be zero).
  void dataset(hid_t loc, const char* name, hid_t file_type, hid_t mem_type,
               const std::vector<hsize_t>& dims, const void* data) {
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;
    Handle space(dims.empty()
                     ? H5Screate(H5S_SCALAR)
                     : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                 H5Sclose);
    Handle d(space.ok()
                 ? H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)
                 : -1,
             H5Dclose);
    if (!d.ok() || (count > 0 && H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) ||
        d.close() < 0) {
      fail(fmt::format("cannot write dataset '{}'", name));
    }
  }
  void dataset_string(hid_t loc, const char* name, const std::string& value) {
    Handle t = string_type();
    const char* p = value.c_str();
    dataset(loc, name, t, t, {}, &p);
  }

  void write(const fs::path& tmp, const Checkpoint& c) {
    const hsize_t n = c.size();
    const auto dim = static_cast<hsize_t>(c.dimension);
    Handle fapl = file_access();
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
    if (!file.ok()) {
      std::error_code ec;
      const fs::path dir = tmp.parent_path().empty() ? fs::path(".") : tmp.parent_path();
      if (!fs::is_directory(dir, ec)) {
        H5Eclear2(H5E_DEFAULT);
        fail(fmt::format("folder '{}' does not exist", dir.string()));
      }
      fail(fmt::format("cannot create the temporary file '{}'", tmp.string()));
    }
    attr_string(file, "format", kCheckpointFormat);
    attr_int32(file, "format_version", kCheckpointFormatVersion);
    attr_int32(file, "dimension", c.dimension);
    attr_int64(file, "particles", static_cast<std::int64_t>(n));
    attr_string(file, "scene", c.scene);
    attr_string(file, "program_version", c.program_version);
    attr_double(file, "time", c.time);
    attr_int64(file, "step", static_cast<std::int64_t>(c.step));
    attr_double(file, "dt", c.dt);
    attr_int64(file, "next_id", c.next_id);
    dataset_string(file, "case", c.case_text);
    dataset_string(file, "rng_state", c.rng_state);
    dataset(file, "solver_state", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {c.solver_state.size()},
            c.solver_state.data());
    if (!c.scheme_state.empty())
      dataset(file, "scheme_state", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {c.scheme_state.size()},
              c.scheme_state.data());

    Handle parts(H5Gcreate2(file, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!parts.ok()) fail("cannot create group '/particles'");
    for_each_field(c, [&](const FieldInfo& f, const auto& v) {
      if (f.checkpoint == nullptr) return;  // a derived field
      using T = typename std::decay_t<decltype(v)>::value_type;
      const std::vector<hsize_t> dims =
          f.shape == FieldShape::Vector ? std::vector<hsize_t>{n, dim} : std::vector<hsize_t>{n};
      dataset(parts, f.checkpoint, H5Types<T>::file(), H5Types<T>::memory(), dims, v.data());
    });
    if (parts.close() < 0) fail("cannot close group '/particles'");

    Handle scalars(H5Gcreate2(file, "scalars", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!scalars.ok()) fail("cannot create group '/scalars'");
    for (const auto& [name, value] : c.scalars) {
      if (name.empty()) fail("a scalar has an empty name");
      attr_double(scalars, name.c_str(), value);
    }
    if (scalars.close() < 0) fail("cannot close group '/scalars'");

    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0 || file.close() < 0) {
      fail(fmt::format("cannot flush and close '{}'", tmp.string()));
    }
    // On disk before the rename, so a crash of the machine cannot leave an empty checkpoint.
    const int fd = ::open(tmp.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
      const std::string why = std::strerror(errno);
      if (fd >= 0) ::close(fd);
      fail(fmt::format("cannot sync '{}': {}", tmp.string(), why));
    }
    ::close(fd);
  }

 private:
  fs::path target_;
};

// ---------------------------------------------------------------------------------------------
// Reading

herr_t collect_name(hid_t /*loc*/, const char* name, const H5A_info_t* /*info*/, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

class Reader {
 public:
  explicit Reader(const fs::path& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw IoError(fmt::format("checkpoint '{}': {}{}", file_.string(), why, hdf5_detail()));
  }

  Checkpoint read() {
    std::error_code ec;
    if (!fs::exists(file_, ec)) fail("no such file");
    if (fs::is_directory(file_, ec)) fail("is a directory");
    const htri_t is_hdf5 = H5Fis_hdf5(file_.c_str());
    if (is_hdf5 <= 0) {
      fail(is_hdf5 == 0 ? "not an HDF5 file" : "cannot be read");
    }
    Handle fapl = file_access();
    Handle file(H5Fopen(file_.c_str(), H5F_ACC_RDONLY, fapl), H5Fclose);
    if (!file.ok()) fail("cannot be opened: truncated or corrupt HDF5 file");

    Checkpoint c;
    const std::string format = attr_string(file, "/", "format");
    if (format != kCheckpointFormat) {
      fail(fmt::format("format is '{}', expected '{}' (not an sph checkpoint)", format,
                       kCheckpointFormat));
    }
    const std::int64_t version = attr_int(file, "/", "format_version");
    if (version != kCheckpointFormatVersion) {
      fail(fmt::format("format_version {} is not supported (this program reads version {})",
                       version, kCheckpointFormatVersion));
    }
    const std::int64_t dim = attr_int(file, "/", "dimension");
    if (dim < 1 || dim > 3) fail(fmt::format("dimension {} (must be 1, 2 or 3)", dim));
    c.dimension = static_cast<int>(dim);
    const std::int64_t n = attr_int(file, "/", "particles");
    if (n < 0) fail(fmt::format("particles is {} (must not be negative)", n));
    c.scene = attr_string(file, "/", "scene");
    c.program_version = attr_string(file, "/", "program_version");
    c.time = attr_double(file, "/", "time");
    c.step = static_cast<long>(attr_int(file, "/", "step"));
    c.dt = attr_double(file, "/", "dt");
    c.next_id = attr_int(file, "/", "next_id");
    c.case_text = dataset_string(file, "/", "case");
    c.rng_state = dataset_string(file, "/", "rng_state");
    c.solver_state = dataset<double>(file, "/", "solver_state", H5T_NATIVE_DOUBLE, H5T_FLOAT, {});
    if (H5Lexists(file, "scheme_state", H5P_DEFAULT) > 0)
      c.scheme_state = dataset<double>(file, "/", "scheme_state", H5T_NATIVE_DOUBLE, H5T_FLOAT, {});

    Handle parts = group(file, "particles");
    const auto un = static_cast<hsize_t>(n);
    const auto ud = static_cast<hsize_t>(dim);
    const char* p = "/particles/";
    for_each_field(c, [&](const FieldInfo& f, auto& v) {
      if (f.checkpoint == nullptr) return;  // a derived field
      using T = typename std::decay_t<decltype(v)>::value_type;
      const std::vector<hsize_t> dims =
          f.shape == FieldShape::Vector ? std::vector<hsize_t>{un, ud} : std::vector<hsize_t>{un};
      v = dataset<T>(parts, p, f.checkpoint, H5Types<T>::memory(), H5Types<T>::kClass, dims);
    });
    parts.close();

    Handle scalars = group(file, "scalars");
    std::vector<std::string> names;
    if (H5Aiterate2(scalars, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names) < 0) {
      fail("cannot list the attributes of '/scalars'");
    }
    for (const std::string& name : names) {
      c.scalars[name] = attr_double(scalars, "/scalars/", name.c_str());
    }
    scalars.close();

    if (const std::string why = inconsistency(c); !why.empty()) fail(why);
    if (file.close() < 0) fail("cannot close");
    return c;
  }

 private:
  Handle group(hid_t loc, const char* name) {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) fail(fmt::format("missing group '/{}'", name));
    Handle g(H5Gopen2(loc, name, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) fail(fmt::format("'/{}' is not a group", name));
    return g;
  }

  // Opens attribute `name` of `loc` (`where` is loc's path, for messages), checks its type class
  // and that it holds one value.
  Handle open_attr(hid_t loc, const char* where, const char* name, H5T_class_t cls,
                   const char* type_name) {
    if (H5Aexists(loc, name) <= 0) fail(fmt::format("missing attribute '{}{}'", where, name));
    Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    if (!a.ok()) fail(fmt::format("cannot open attribute '{}{}'", where, name));
    Handle t(H5Aget_type(a), H5Tclose);
    Handle s(H5Aget_space(a), H5Sclose);
    if (!t.ok() || H5Tget_class(t) != cls) {
      fail(fmt::format("attribute '{}{}' is not {}", where, name, type_name));
    }
    if (!s.ok() || H5Sget_simple_extent_npoints(s) != 1) {
      fail(fmt::format("attribute '{}{}' is not a single value", where, name));
    }
    return a;
  }
  std::int64_t attr_int(hid_t loc, const char* where, const char* name) {
    Handle a = open_attr(loc, where, name, H5T_INTEGER, "an integer");
    std::int64_t v = 0;
    if (H5Aread(a, H5T_NATIVE_INT64, &v) < 0) {
      fail(fmt::format("cannot read attribute '{}{}'", where, name));
    }
    return v;
  }
  double attr_double(hid_t loc, const char* where, const char* name) {
    Handle a = open_attr(loc, where, name, H5T_FLOAT, "a floating-point number");
    double v = 0;
    if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) {
      fail(fmt::format("cannot read attribute '{}{}'", where, name));
    }
    return v;
  }
  std::string attr_string(hid_t loc, const char* where, const char* name) {
    Handle a = open_attr(loc, where, name, H5T_STRING, "a string");
    Handle t(H5Aget_type(a), H5Tclose);
    Handle s(H5Aget_space(a), H5Sclose);
    return read_string(
        t, s, [&](hid_t mem, void* buf) { return H5Aread(a, mem, buf); },
        fmt::format("attribute '{}{}'", where, name));
  }

  Handle open_dataset(hid_t loc, const char* where, const char* name) {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
      fail(fmt::format("missing dataset '{}{}'", where, name));
    }
    Handle d(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    if (!d.ok()) fail(fmt::format("'{}{}' is not a dataset", where, name));
    return d;
  }
  std::string dataset_string(hid_t loc, const char* where, const char* name) {
    Handle d = open_dataset(loc, where, name);
    Handle t(H5Dget_type(d), H5Tclose);
    Handle s(H5Dget_space(d), H5Sclose);
    const std::string what = fmt::format("dataset '{}{}'", where, name);
    if (!t.ok() || H5Tget_class(t) != H5T_STRING) fail(what + " is not a string");
    if (!s.ok() || H5Sget_simple_extent_npoints(s) != 1) fail(what + " is not a single string");
    return read_string(
        t, s,
        [&](hid_t mem, void* buf) { return H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); },
        what);
  }

  // One string of file type `t` (variable or fixed length) through `read(mem_type, buffer)`.
  template <class ReadFn>
  std::string read_string(hid_t t, hid_t space, ReadFn read, const std::string& what) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!mem.ok()) fail("cannot read " + what);
    H5Tset_cset(mem, H5Tget_cset(t));
    if (H5Tis_variable_str(t) > 0) {
      H5Tset_size(mem, H5T_VARIABLE);
      char* p = nullptr;
      if (read(mem, &p) < 0) fail("cannot read " + what);
      std::string out = p != nullptr ? p : "";
      H5Dvlen_reclaim(mem, space, H5P_DEFAULT, &p);
      return out;
    }
    const std::size_t size = H5Tget_size(t);
    if (size == 0) fail("cannot read " + what);
    H5Tset_size(mem, size);
    H5Tset_strpad(mem, H5T_STR_NULLPAD);
    std::string out(size, '\0');
    if (read(mem, out.data()) < 0) fail("cannot read " + what);
    out.resize(std::strlen(out.c_str()));
    return out;
  }

  // A numeric dataset of type class `cls` and shape `dims` (empty: any 1-D length).
  template <class T>
  std::vector<T> dataset(hid_t loc, const char* where, const char* name, hid_t mem_type,
                         H5T_class_t cls, const std::vector<hsize_t>& dims) {
    Handle d = open_dataset(loc, where, name);
    Handle t(H5Dget_type(d), H5Tclose);
    Handle s(H5Dget_space(d), H5Sclose);
    const std::string what = fmt::format("dataset '{}{}'", where, name);
    if (!t.ok() || H5Tget_class(t) != cls) {
      fail(what + (cls == H5T_FLOAT ? " is not floating-point" : " is not integer"));
    }
    if (!s.ok()) fail("cannot read " + what);
    const int rank = H5Sget_simple_extent_ndims(s);
    std::vector<hsize_t> got(rank > 0 ? static_cast<std::size_t>(rank) : 0);
    if (rank < 0 || H5Sget_simple_extent_dims(s, got.data(), nullptr) < 0) {
      fail("cannot read the shape of " + what);
    }
    const std::size_t want_rank = dims.empty() ? 1 : dims.size();
    if (got.size() != want_rank || (!dims.empty() && got != dims)) {
      fail(fmt::format("{} has shape [{}], expected [{}]", what, fmt::join(got, ", "),
                       dims.empty() ? std::string("k") : fmt::format("{}", fmt::join(dims, ", "))));
    }
    hsize_t count = 1;
    for (hsize_t g : got) count *= g;
    std::vector<T> out;
    try {
      out.resize(count);
    } catch (const std::exception&) {
      fail(fmt::format("{} is too large ({} values)", what, count));
    }
    if (count > 0 && H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
      fail("cannot read " + what);
    }
    return out;
  }

  fs::path file_;
};

}  // namespace

void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c) {
  const QuietHdf5 quiet;
  Writer writer(file);
  if (const std::string why = inconsistency(c); !why.empty()) {
    throw IoError(fmt::format("cannot write checkpoint '{}': {}", file.string(), why));
  }
  write_atomic(file, [&](const fs::path& tmp) { writer.write(tmp, c); });
  // Make the rename itself durable; failure here does not undo the (already visible) checkpoint.
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  const QuietHdf5 quiet;
  return Reader(file).read();
}

}  // namespace sph::io
