#pragma once
// Every output file of every tool is written as PATH.partial and renamed to PATH when complete, so
// that a crash, an error or an interruption never leaves a file that looks complete: PATH is
// either the whole result or absent (or the previous run's whole result).

#include <fstream>
#include <string>

namespace suffusion::tools
{
class AtomicFile
{
public:
  /// Opens PATH.partial; throws std::invalid_argument naming PATH when it cannot be created.
  explicit AtomicFile(const std::string &path);
  /// Removes PATH.partial unless committed.
  ~AtomicFile();
  AtomicFile(const AtomicFile &) = delete;
  AtomicFile &operator=(const AtomicFile &) = delete;

  std::ostream &stream() { return out_; }
  /// Closes and renames PATH.partial to PATH; throws std::runtime_error naming PATH on failure.
  void commit();

private:
  std::string path_, temporary_;
  std::ofstream out_;
  int registration_ = -1;  ///< the slot that lets an interruption remove the temporary
  bool committed_ = false;
};

/// The whole of `text` as PATH, through an AtomicFile.
void write_file_atomically(const std::string &path, const std::string &text);
}  // namespace suffusion::tools
