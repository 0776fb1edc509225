// Input: a path ("-" for standard input) -> at most a bounded number of bytes.
//
// Reads files, pipes and devices alike, in chunks, and stops one byte past
// the limit, so an endless or huge input (/dev/zero, `yes |`) costs at most
// max_bytes + 1 bytes of memory and ends at once. The caller decides what an
// input over its limit means (the compiler reports E0002 for a scene).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "import.h"

namespace sdf {

// The limit on a points file (--points): millions of points (a line of three
// numbers takes 6 to 60 bytes); the parsed points take about as much again.
inline constexpr size_t kMaxPointsBytes = size_t{64} << 20;  // 64 MiB

// Reads path into out. On success out holds the whole input, or, when the
// input is longer than max_bytes, its first max_bytes + 1 bytes (test
// out.size() > max_bytes). On failure (cannot open, read error) returns false
// with why set to the system's reason; a path holding a NUL byte fails so
// without being opened.
bool read_input(const std::string& path, size_t max_bytes, std::string& out, std::string& why);

// The reader of imported scene files (import.h's ImportReader), by the same
// rules as read_input, and only for regular files: the path is looked at
// (stat) before it is opened, so a folder, a FIFO or a device (/dev/zero) is
// NotRegular without being read or waited on, and opened without blocking and
// looked at again (fstat), so a file swapped for a FIFO in between is caught
// too. A path that does not exist (or passes through a non-folder) is Missing;
// a path holding a NUL byte is Unreadable without being looked at (the system
// would read only the part before the NUL); any other failure is Unreadable
// with the system's reason. The identity is the file's device and inode.
ImportedFile read_import(const std::string& path, size_t max_bytes);

// A reader by read_import's rules that reads only files inside the folders
// roots (each taken with its links resolved; one that does not exist holds
// nothing). A path is made absolute and normal ("a/../b" is "b") and, when
// it is not inside a root by name, is Outside without the file system being
// asked about it. Otherwise it is opened one component at a time from its
// root, following no link; at a link the walk starts again from the link's
// target, which must be inside a root too, so a link inside a root that
// points outside is Outside, and a folder swapped for a link meanwhile
// cannot lead the walk out either.
ImportReader confined_import_reader(const std::vector<std::string>& roots);

// The identity read_import gives the file at path; empty when it cannot be
// looked at (standard input).
std::string file_identity(const std::string& path);

}  // namespace sdf
