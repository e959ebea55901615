#pragma once
// Where stem finds its data files at run time: the method presets (config/*.yaml) and the built-in
// scene definitions (scenes/*.yaml). A binary of the build tree reads them from the source tree; an
// installed one from <prefix>/share/stem (the same layout: config/, scenes/).

#include <string>

namespace stem {

/// The data directory (the one holding config/ and scenes/): the first of
///  1. the environment variable STEM_DATA_DIR when it is set and not empty (used as given);
///  2. <directory of the running executable>/../share/stem when it holds config/ (an installed
///     `stem` command, wherever its prefix was installed or unpacked to);
///  3. the source tree (compiled in) when the running executable lies in the build tree;
///  4. <install prefix>/share/stem (compiled in) when it holds config/ (a program of someone else
///     linked against the installed libraries).
/// Throws stem::Error naming the places tried (and STEM_DATA_DIR) when none applies.
std::string dataDirectory();

/// Absolute path of the running executable ("" when the platform does not tell).
std::string executablePath();

}  // namespace stem
