#include "core/errors.h"

namespace glovebake {
namespace {

std::string join(const std::string& source, const std::string& place, const std::string& detail) {
  std::string text = source;
  if (!place.empty()) text += ":" + place;
  return text + ": " + detail;
}

}  // namespace

InputError::InputError(std::string source, std::string place, std::string detail)
    : std::runtime_error(join(source, place, detail)),
      source_(std::move(source)),
      place_(std::move(place)),
      detail_(std::move(detail)) {}

OutputError::OutputError(std::string path, std::string detail)
    : std::runtime_error(path + ": " + detail), path_(std::move(path)) {}

}  // namespace glovebake
