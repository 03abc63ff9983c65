#pragma once
// Whole text files in and out: the one home for both, shared by every reader and writer of the
// io layer and the FE runs.
#include <optional>
#include <string>

namespace densa::io {

// The file's bytes, read in one pass into a string sized from the file (a stream copy through
// a stringbuf grew and copied it several times); nullopt when it cannot be opened. Throws
// InputError naming the file when a read fails part-way.
std::optional<std::string> read_text_file(const std::string& path);

// Writes text atomically (temporary file + rename), so no half-written file is left behind as
// if complete. Throws InputError when the folder is missing or the write fails.
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace densa::io
