#include "locoman/runtime/output_dir.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sys/stat.h>

#include "locoman/core/error.hpp"
#include "locoman/runtime/run_report.hpp"

namespace locoman {
namespace {

constexpr const char* kSummary = "summary.json";

bool isFilesystemRoot(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(dir, ec).lexically_normal();
  return !ec && p == p.root_path();
}

void removeIfPresent(const std::string& path) {
  if (std::remove(path.c_str()) != 0 && errno != ENOENT)
    throw Error("cannot remove the previous run's " + path + ": " + std::strerror(errno));
}

}  // namespace

const std::vector<std::string>& simulationOutputs() {
  static const std::vector<std::string> kNames = {"summary.json", "timeseries.csv", "can.log", "view.json", "run.lmlog"};
  return kNames;
}

void validateOutputDir(const std::string& dir) {
  if (dir.empty()) throw Error("an empty path is not an output folder");
  if (isFilesystemRoot(dir)) throw Error("refusing to write run outputs into the filesystem root");
  struct stat st {};
  if (stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) throw Error(dir + " exists and is not a folder");
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw RunFailure("cannot write " + tmp + ": " + std::strerror(errno));
    f << text;
    f.flush();
    if (!f) throw RunFailure("error while writing " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw RunFailure("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
}

OutputDir::OutputDir(std::string dir, std::vector<std::string> names) : dir_(std::move(dir)), names_(std::move(names)) {
  validateOutputDir(dir_);
  makeDirectories(dir_);  // a folder that cannot be made is bad input (Error), like a bad path
  for (const std::string& n : names_) {
    removeIfPresent(finalPath(n));
    removeIfPresent(partialPath(n));
  }
}

OutputDir::~OutputDir() {
  if (!committed_ && !failed_)
    fail("the run stopped before its outputs were complete (see the command's error message)");
}

void OutputDir::check(const std::string& name) const {
  if (std::find(names_.begin(), names_.end(), name) == names_.end())
    throw Error("output folder: '" + name + "' is not one of the declared outputs");
}

std::string OutputDir::finalPath(const std::string& name) const { return dir_ + "/" + name; }

std::string OutputDir::partialPath(const std::string& name) const {
  check(name);
  return dir_ + "/." + name + ".partial";
}

void OutputDir::write(const std::string& name, const std::string& text) {
  const std::string p = partialPath(name);
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  if (!f) throw RunFailure("cannot write " + p + ": " + std::strerror(errno));
  f << text;
  f.flush();
  if (!f) throw RunFailure("error while writing " + p);
}

void OutputDir::commit() {
  if (failed_) throw RunFailure("output folder " + dir_ + ": commit after fail");
  std::vector<std::string> order = names_;
  // summary.json last: its presence says the set is complete.
  std::stable_partition(order.begin(), order.end(), [](const std::string& n) { return n != kSummary; });
  for (const std::string& n : order) {
    const std::string from = partialPath(n), to = finalPath(n);
    struct stat st {};
    if (stat(from.c_str(), &st) != 0) continue;  // an output this run did not produce
    if (std::rename(from.c_str(), to.c_str()) != 0)
      throw RunFailure("cannot rename " + from + " to " + to + ": " + std::strerror(errno));
  }
  committed_ = true;
}

void OutputDir::fail(const std::string& reason) noexcept {
  failed_ = true;
  try {
    for (const std::string& n : names_) {
      std::remove(partialPath(n).c_str());
      std::remove(finalPath(n).c_str());
    }
    writeFileAtomically(finalPath(kSummary), std::string("{\n  \"ok\": false,\n  \"failed\": true,\n  \"error\": ") +
                                                  jsonString(reason) + "\n}\n");
  } catch (const std::exception& e) {
    std::cerr << "output folder " << dir_ << ": cannot mark the run failed: " << e.what() << "\n";
  }
}

}  // namespace locoman
