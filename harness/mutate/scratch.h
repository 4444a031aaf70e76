// The scratch copy of the library that `shaderconf mutate` applies its mutants to.
//
// It holds the library's regular files and directories only. A symbolic link is not followed
// (`docs -> /usr/share/doc` would copy a file system's worth, a link loop would never end),
// as the library walk of `run` and `coverage` does not follow one (harness/compile/
// library_index.cpp), and a link to a file is left out too: what was left out is listed, for
// the run to say so. Every copied file and directory is writable by its owner: a read-only
// tree (a package, a checkout on a read-only mount) is mutated by a user who is not root.
//
// It sits in $TMPDIR (std::filesystem::temp_directory_path()), named shaderconf-mutate-XXXXXX,
// and is removed on every way out of the run:
//   - the destructor removes it (a normal end, and an exception after set-up);
//   - a failure while setting it up removes it before the constructor throws (a throwing
//     constructor runs no destructor);
//   - a signal, SIGKILL included, ends the process: a janitor process started right after the
//     directory is made then removes it. The janitor waits on a socket whose other end only the
//     run holds; it reads "done" when the run removed the directory itself, and end of file
//     when the run died, and removes the directory. It is a session of its own, ignoring
//     SIGINT, SIGTERM and SIGHUP, so that the Ctrl-C or the hangup that ends the run's process
//     group does not end it too;
//   - where even the janitor is gone (a container killed whole), the next run removes it: the
//     directory's `owner` file names the run's process by pid and start time (a recycled pid is
//     not the owner), and remove_stale_scratch() removes every shaderconf-mutate-* directory
//     whose owner no longer runs, as write_file_atomically sweeps the temporary files of dead
//     writers (harness/report/results.cpp).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace sc {

struct LibraryConfig;

// Copies the regular files and directories below `from` into `to`, a directory made here (it
// must not exist), each writable by its owner. A link to a regular file is copied as that
// file (as `run` reads it); links to directories, loops, dangling links and everything else
// that is neither a regular file nor a directory are left out, not followed: their paths
// relative to `from` are returned. A `.git` directory is not copied. A file or directory that cannot be read or written is an sc::Error
// naming it: a copy missing a file would judge another library.
std::vector<std::string> copy_regular_tree(const std::filesystem::path& from, const std::filesystem::path& to);

class ScratchLibrary {
 public:
  static constexpr const char* kPrefix = "shaderconf-mutate-";
  static constexpr const char* kOwnerFile = "owner";

  // Makes the directory in $TMPDIR, starts its janitor, copies `library` into it, and points
  // the copy's shaderconf.json at the include directories `config` (the original's, read by a
  // Compiler of `library`) resolved: a relative include directory names a place beside the
  // original tree, not beside the copy. One below the library root is its copy.
  ScratchLibrary(const std::filesystem::path& library, const LibraryConfig& config);
  ~ScratchLibrary();
  ScratchLibrary(const ScratchLibrary&) = delete;
  ScratchLibrary& operator=(const ScratchLibrary&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path library() const { return dir_ / "library"; }
  // What the copy left out (copy_regular_tree), relative to the library root.
  const std::vector<std::string>& skipped() const { return skipped_; }

  // Called first in a process forked (without exec) from the one that made this: it lets go
  // of the janitor's socket, which only the run may hold (else the janitor would wait for this
  // process too), and dies with its parent, so that it writes nothing into the directory after
  // the run is gone and the janitor has removed it.
  void in_forked_child() const;

 private:
  void start_janitor();
  void remove();

  std::filesystem::path dir_;
  std::vector<std::string> skipped_;
  pid_t owner_ = -1, janitor_ = -1;
  int janitor_socket_ = -1;
};

// The record of a process in a scratch directory's owner file: its pid, its start time
// (/proc/PID/stat, field 22), the boot it runs in and its pid namespace. Empty where /proc
// cannot tell.
std::string owner_record(pid_t pid);

// Whether the process an owner record names no longer runs: another boot, or in this boot and
// pid namespace no process of that pid and start time. False where it cannot tell (a record
// of another pid namespace, sharing this $TMPDIR; a record that is not one).
bool owner_is_gone(const std::string& record);

// Removes the shaderconf-mutate-* directories in `tmp` left by runs that no longer run: those
// whose owner is gone, and those without an owner file a day after they were made (a run
// writes it within a moment; older versions wrote none). Returns what it removed.
std::vector<std::filesystem::path> remove_stale_scratch(const std::filesystem::path& tmp);

}  // namespace sc
