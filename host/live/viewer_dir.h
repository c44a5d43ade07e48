// Where `radiosity serve` finds the viewer's files (index.html, viewer.js and three.js under
// node_modules/three).
#pragma once

#include <string>

namespace radiosity {

// `given` (--viewer-dir) where not empty; else share/radiosity/viewer beside the program's
// bin/ folder (where `cmake --install` puts it); else the viewer/ folder of the source tree the
// program was built from. Throws InputError where the folder has no index.html; warns (stderr)
// where it has no three.js.
std::string find_viewer_dir(const std::string& given);

}  // namespace radiosity
