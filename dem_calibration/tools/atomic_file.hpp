#pragma once
// Output files written to PATH.part and renamed when complete, so that no partial file looks
// complete. Shared by suffusion-dem and suffusion-calibrate.
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace suffusion::dem::tools {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)), temporary_(path_ + ".part") {
    out_.open(temporary_, std::ios::trunc);
    if (!out_) throw std::invalid_argument(path_ + ": cannot open for writing");
  }
  ~AtomicFile() {
    if (!committed_) {
      out_.close();
      std::remove(temporary_.c_str());
    }
  }
  std::ostream& stream() { return out_; }
  void commit() {
    out_.close();
    if (!out_) throw std::runtime_error(path_ + ": write failed");
    if (std::rename(temporary_.c_str(), path_.c_str()) != 0) throw std::runtime_error(path_ + ": rename failed");
    committed_ = true;
  }

 private:
  std::string path_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

inline void write_json(const std::string& path, const nlohmann::json& value) {
  AtomicFile file(path);
  file.stream() << value.dump(2) << '\n';
  file.commit();
}

}  // namespace suffusion::dem::tools
