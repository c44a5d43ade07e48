// libFuzzer harness: JSON scene text through its limits and its parser. Any outcome but a
// description or an InputError is a bug.
#include <cstdint>
#include <string>

#include "scene/scene_json.h"
#include "scene/text_encoding.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    radiosity::read_scene_json("fuzz.json", radiosity::decoded_text("fuzz.json", bytes));
  } catch (const radiosity::InputError&) {
  }
  return 0;
}
