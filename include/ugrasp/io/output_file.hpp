// Writing results so that a failed run never leaves a half-written file (docs/design.md "Exit
// codes").
//
// write_file_atomically writes to "<path>.tmp.<pid>" in the same directory, flushes, then
// renames over <path>; on any error the temporary is removed and InputError names the path.
#pragma once

#include <string>

namespace ugrasp::io {

void write_file_atomically(const std::string& path, const std::string& contents);

/// Throws the InputError write_file_atomically would give for the usual mistakes (the directory
/// does not exist, the path is a directory), without writing anything: a command that writes
/// several files checks them all first, so that a bad second path leaves the first untouched.
void check_output_path(const std::string& path);

/// Writes `contents` to `path`, or to stdout when path is empty or "-".
void write_output(const std::string& path, const std::string& contents);

/// Whole file as a string; InputError("<path>", "cannot read ...") when missing or unreadable.
std::string read_text_file(const std::string& path);

}  // namespace ugrasp::io
