#include "suffusion/tools/atomic_file.hpp"

#include "suffusion/tools/interruption.hpp"

#include <cstdio>
#include <stdexcept>

namespace suffusion::tools
{
AtomicFile::AtomicFile(const std::string &path) : path_(path), temporary_(path + ".partial")
{
  // Registered before it exists: a signal between the two steps removes nothing, which is right.
  registration_ = register_temporary(temporary_);
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_)
  {
    release_temporary(registration_);
    throw std::invalid_argument(path_ + ": cannot open for writing");
  }
}

AtomicFile::~AtomicFile()
{
  if (!committed_)
  {
    out_.close();
    std::remove(temporary_.c_str());
  }
  release_temporary(registration_);
}

void AtomicFile::commit()
{
  out_.close();
  if (!out_)
    throw std::runtime_error(path_ + ": write failed");
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(path_ + ": cannot rename " + temporary_ + " to it");
  committed_ = true;
}

void write_file_atomically(const std::string &path, const std::string &text)
{
  AtomicFile file(path);
  file.stream() << text;
  file.commit();
}
}  // namespace suffusion::tools
