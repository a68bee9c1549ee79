#include "locoman/core/input_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "locoman/core/error.hpp"

namespace locoman {

std::size_t checkInputFile(const std::string& path, std::size_t max_bytes, const std::string& what) {
  if (path.empty()) throw Error("an empty path is not a " + what);
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    throw Error(path + ": cannot open " + what + ": " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a folder, expected a " + what);
  if (!S_ISREG(st.st_mode)) throw Error(path + ": is not a regular file, expected a " + what);
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    throw Error(path + ": " + what + " of " + std::to_string(st.st_size) + " bytes is larger than the limit of " +
                std::to_string(max_bytes) + " bytes");
  return static_cast<std::size_t>(st.st_size);
}

std::string readInputFile(const std::string& path, std::size_t max_bytes, const std::string& what) {
  const std::size_t size = checkInputFile(path, max_bytes, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read " + what + ": " + std::strerror(errno));
  std::string text;
  // One byte more than stat() reported, to notice a file that grew since.
  text.resize((size < max_bytes ? size : max_bytes) + 1);
  in.read(&text[0], static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw Error(path + ": read error in " + what);
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > size) throw Error(path + ": " + what + " grew while being read");
  return text;
}

}  // namespace locoman
