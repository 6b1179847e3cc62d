// SPDX-License-Identifier: MIT
#pragma once
/// \file output_file.hpp
/// Safe output files: the one way canyon's tool, simulator and report write a file.
///
/// - check_output() validates an output path before any input is read: not empty, not a directory,
///   its directory exists (or can be created) and is writable. Symbolic links are followed to the
///   file they name, so the link itself survives.
/// - check_not_inputs() refuses an output that is the same file as an input (std::filesystem::equivalent
///   when both exist, the same normalised absolute path otherwise) or as another output.
/// - OutputFile writes a regular file through a temporary `NAME.partial` in the target's directory,
///   renamed over the target only when complete (a failed run leaves the old file, or none). A target
///   that exists and is not a regular file (character device such as /dev/null, FIFO, socket), and any
///   path under /dev or /proc (/dev/stdout, /dev/fd/N, whatever they point to), is written in place:
///   renaming over it would replace the node instead of writing to it.
///
/// \code
///   const io::OutputTarget out = io::check_output(path, "--out");   // before reading inputs
///   io::check_not_inputs({out}, {{"--log", log_path}});
///   ...
///   io::write_output(out, [&](const std::string& p) { write_solution_csv(p, sol); });
/// \endcode

#include <canyon/util/error.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace canyon::io {

/// An output path, checked by check_output().
struct OutputTarget {
  std::string path;              ///< as given (for messages)
  std::string option;            ///< what named it, e.g. "--out" (for messages)
  std::filesystem::path file;    ///< the file that receives the content (symbolic links followed)
  bool write_through = false;    ///< written in place: not a regular file, or under /dev or /proc
};

/// A named input path (option and path) for check_not_inputs(); empty paths are ignored.
struct NamedPath {
  std::string option;
  std::string path;
};

namespace detail {

namespace fs = std::filesystem;

inline std::string os_reason() { return std::strerror(errno); }

/// `p` absolute and normalised, symbolic links resolved as far as the path exists.
inline fs::path normal_path(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  fs::path c = fs::weakly_canonical(a, ec);
  return ec ? a.lexically_normal() : c;
}

/// Follows a chain of symbolic links ending in a missing file (a dangling link): the path a new file
/// must be created at so that the link names it.
inline fs::path follow_dangling_links(fs::path p, const std::string& what) {
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) throw Error(what + ": too many levels of symbolic links");
    const fs::path t = fs::read_symlink(p, ec);
    if (ec) throw Error(what + ": cannot read the symbolic link " + p.string() + ": " + ec.message());
    p = t.is_absolute() ? t : p.parent_path() / t;
  }
  return normal_path(p);
}

/// The nearest existing ancestor of `dir` must be a directory canyon may create entries in.
inline void check_writable_directory(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  fs::path d = dir.empty() ? fs::path(".") : dir;
  while (!fs::exists(d, ec)) {
    const fs::path parent = d.parent_path();
    if (parent.empty()) {  // a relative path of one component: the working directory
      d = ".";
      break;
    }
    if (parent == d) break;
    d = parent;
  }
  if (!fs::is_directory(d, ec)) throw Error(what + ": " + d.string() + " is not a directory");
  if (::access(d.c_str(), W_OK | X_OK) != 0)
    throw Error(what + ": cannot write in the directory " + d.string() + ": " + os_reason());
}

inline bool is_device_path(const std::string& path) {
  const fs::path a = fs::path(path).is_absolute() ? fs::path(path).lexically_normal() : fs::path();
  const std::string s = a.string();
  return s.rfind("/dev/", 0) == 0 || s.rfind("/proc/", 0) == 0;
}

}  // namespace detail

/// Checks `path` as the output file named by `option`; canyon::Error naming both if it cannot be
/// written. With `create_parents`, missing parent directories are fine when they can be created
/// (the caller creates them before writing).
inline OutputTarget check_output(const std::string& path, const std::string& option, bool create_parents = false) {
  namespace fs = std::filesystem;
  const std::string what = option + " '" + path + "'";
  if (path.empty()) throw Error(option + ": empty file name");
  OutputTarget t{path, option, {}, false};
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symbolic links
  if (fs::exists(st)) {
    if (fs::is_directory(st)) throw Error(what + " is a directory; give a file name");
    t.write_through = !fs::is_regular_file(st) || detail::is_device_path(path);
    t.file = t.write_through ? fs::path(path) : detail::normal_path(path);
    if (t.write_through && ::access(path.c_str(), W_OK) != 0)
      throw Error(what + ": cannot write: " + detail::os_reason());
    if (t.write_through) return t;
  } else {
    if (detail::is_device_path(path)) throw Error(what + ": no such device or file");
    t.file = detail::follow_dangling_links(path, what);
  }
  const fs::path dir = t.file.parent_path();
  if (!create_parents && !fs::is_directory(dir, ec))
    throw Error(what + ": the directory " + dir.string() + " does not exist");
  detail::check_writable_directory(dir, what);
  return t;
}

/// Checks `dir` as an output directory named by `option` (it may not exist yet: then it must be
/// creatable). canyon::Error if it is empty, exists as something other than a directory, or cannot
/// be written.
inline void check_output_directory(const std::string& dir, const std::string& option) {
  namespace fs = std::filesystem;
  const std::string what = option + " '" + dir + "'";
  if (dir.empty()) throw Error(option + ": empty directory name");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(what + " exists and is not a directory");
  detail::check_writable_directory(dir, what);
}

/// True if `a` and `b` name the same file: std::filesystem::equivalent when both exist, otherwise the
/// same absolute normalised path (symbolic links resolved as far as they exist).
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) return std::filesystem::equivalent(a, b, ec);
  return detail::normal_path(a) == detail::normal_path(b);
}

/// canyon::Error if an output is the same file as an input, or two outputs are the same file (outputs
/// written in place, such as /dev/null, may be shared).
inline void check_not_inputs(const std::vector<OutputTarget>& outputs, const std::vector<NamedPath>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const OutputTarget& o = outputs[i];
    for (const NamedPath& in : inputs)
      if (!in.path.empty() && same_file(o.file, in.path))
        throw Error(o.option + " '" + o.path + "' is the input " + in.option + " '" + in.path +
                    "': canyon never overwrites an input; choose another output");
    for (std::size_t j = 0; j < i; ++j)
      if (!o.write_through && !outputs[j].write_through && same_file(o.file, outputs[j].file))
        throw Error(outputs[j].option + " '" + outputs[j].path + "' and " + o.option + " '" + o.path +
                    "' are the same file; give two different outputs");
  }
}

/// One output being written. path() is where the writer writes: a fresh temporary `NAME.partial`
/// beside the target (or the target itself when written in place); commit() renames it over the
/// target. Destroyed without commit(), the temporary is removed.
class OutputFile {
 public:
  /// `in_place`: write the target directly (rows visible as they are written, e.g. a live track);
  /// symbolic links are still followed and non-regular files written through.
  explicit OutputFile(OutputTarget target, bool in_place = false) : t_(std::move(target)) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(t_.file.parent_path(), ec);
    if (ec) throw Error(t_.option + " '" + t_.path + "': cannot create " + t_.file.parent_path().string() + ": " + ec.message());
    if (t_.write_through || in_place) {
      direct_ = true;
      write_path_ = t_.file.string();
      return;
    }
    const std::string base = t_.file.string() + ".partial";
    for (int k = 0; k < 1000; ++k) {
      const std::string p = k == 0 ? base : base + "." + std::to_string(k);
      const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd >= 0) {
        ::close(fd);
        write_path_ = p;
        return;
      }
      if (errno != EEXIST) throw Error(t_.option + " '" + t_.path + "': cannot create " + p + ": " + detail::os_reason());
    }
    throw Error(t_.option + " '" + t_.path + "': cannot create a temporary file beside it (" + base + ".*)");
  }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile() {
    if (!direct_ && !committed_) {
      std::error_code ec;
      std::filesystem::remove(write_path_, ec);
    }
  }

  /// Where the writer writes.
  const std::string& path() const noexcept { return write_path_; }
  const OutputTarget& target() const noexcept { return t_; }

  /// The content is complete: move it to the target (keeping an existing target's permissions).
  void commit() {
    namespace fs = std::filesystem;
    committed_ = true;
    if (direct_) return;
    std::error_code ec;
    const fs::file_status old = fs::status(t_.file, ec);
    if (fs::is_regular_file(old)) fs::permissions(write_path_, old.permissions(), ec);
    fs::rename(write_path_, t_.file, ec);
    if (ec) {
      committed_ = false;
      throw Error(t_.option + " '" + t_.path + "': cannot rename " + write_path_ + " to " + t_.file.string() + ": " +
                  ec.message());
    }
  }

 private:
  OutputTarget t_;
  std::string write_path_;
  bool direct_ = false;
  bool committed_ = false;
};

/// Writes one output: `write(path)` writes the whole content to `path`, then it is committed.
template <typename Write>
void write_output(const OutputTarget& target, Write&& write) {
  OutputFile f(target);
  write(f.path());
  f.commit();
}

/// check_output(path, option, true) then write_output().
template <typename Write>
void write_output(const std::string& path, const std::string& option, Write&& write) {
  write_output(check_output(path, option, true), std::forward<Write>(write));
}

/// Writes `text` as the whole content of the output `path` (write_output); canyon::Error with the
/// operating system's reason if it cannot.
inline void write_text_output(const std::string& path, const std::string& option, std::string_view text) {
  write_output(path, option, [&](const std::string& p) {
    std::FILE* f = std::fopen(p.c_str(), "wb");
    if (f == nullptr) throw Error(p + ": cannot open file for writing: " + detail::os_reason());
    const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const int err = errno;
    if (std::fclose(f) != 0 || !wrote) throw Error(p + ": write error: " + std::strerror(wrote ? errno : err));
  });
}

}  // namespace canyon::io
