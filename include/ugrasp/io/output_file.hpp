// Writing results so that a failed run never leaves a half-written file (DESIGN "Exit codes").
//
// write_file_atomically writes to "<path>.tmp.<pid>" in the same directory, flushes, then
// renames over <path>; on any error the temporary is removed and InputError names the path.
#pragma once

#include <string>

namespace ugrasp::io {

void write_file_atomically(const std::string& path, const std::string& contents);

/// Writes `contents` to `path`, or to stdout when path is empty or "-".
void write_output(const std::string& path, const std::string& contents);

/// Whole file as a string; InputError("<path>", "cannot read ...") when missing or unreadable.
std::string read_text_file(const std::string& path);

}  // namespace ugrasp::io
