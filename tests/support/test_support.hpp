// Helpers shared by tipcast's tests: run the tipcast binary, scratch directories, files.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tipcast_test {

/// True in an AddressSanitizer or ThreadSanitizer build: tests that limit the address space
/// (RLIMIT_AS) skip themselves there, the sanitizers' shadow memory needs terabytes of it.
inline constexpr bool kSanitized =
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    true;
#else
    false;
#endif

struct CommandResult {
  int exit_code = -1;  ///< exit status, or 128 + signal when killed by one
  std::string out;     ///< stdout
  std::string err;     ///< stderr
};

/// Runs `program args...` with optional extra environment variables and stdin closed;
/// waits for it and captures both output streams.
CommandResult run_command(const std::string& program, const std::vector<std::string>& args,
                          const std::map<std::string, std::string>& env = {});

/// Runs build/bin/tipcast with the given arguments.
CommandResult run_tipcast(const std::vector<std::string>& args, const std::map<std::string, std::string>& env = {});

/// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

void write_file(const std::filesystem::path& path, const std::string& text);
std::string read_file(const std::filesystem::path& path);

/// One row of a recorded image topic's index (`t,t_avail,file`).
struct FrameRow {
  double t = 0.0, t_avail = 0.0;
  std::string file;  ///< relative to the recording directory
};
/// Reads an image topic's index CSV; throws std::runtime_error on a wrong header.
std::vector<FrameRow> read_frame_index(const std::filesystem::path& csv);

/// The rows of a numeric CSV (a recorded scalar, vector3 or truth topic), header skipped.
std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& csv);

/// Every regular file under `dir`, as relative path -> contents (for comparing recordings).
std::map<std::string, std::string> read_tree(const std::filesystem::path& dir);

/// Paths baked in at build time.
std::filesystem::path tipcast_binary();
std::filesystem::path source_dir();
std::filesystem::path build_dir();
std::filesystem::path plugin_dir();

}  // namespace tipcast_test
