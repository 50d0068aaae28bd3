#pragma once
/// File IO: PCD (through PCL's reader and writer), PLY/OBJ/STL meshes, and atomic writes.
/// Every reader returns a Result whose failure message names the file and the problem; every writer
/// writes to a temporary file beside the target and renames it, so no partial output is left behind.
#include <filesystem>
#include <functional>
#include <string>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::core {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// PCL prints its warnings and errors on the console, beside ours and without the file's name; the
/// testbed reports failures itself. Every user of PCL calls this first: from then on PCL prints
/// nothing (idempotent, thread-safe).
void SilencePclConsole();

/// Reads a PCD file: fields x y z (required), label (any integer type, optional; also read from a
/// field named "label"), view and part (optional), normal_x/y/z (optional); WIDTH/HEIGHT/VIEWPOINT kept.
/// Refused, naming the point and field: a coordinate that is infinite or beyond kMaxCoordinateM (NaN
/// is no return), coordinates not of floating type, a view or part that is no whole number >= 0.
Result<PointCloud> ReadPcd(const std::filesystem::path& path);
/// Writes fields x y z [label] [view] [part] [normal_x normal_y normal_z] with the cloud's width, height and
/// VIEWPOINT (= X_WS). Labels are 4-byte unsigned ("U 4").
Status WritePcd(const std::filesystem::path& path, const PointCloud& cloud,
                PcdEncoding encoding = PcdEncoding::kBinaryCompressed);

/// Reads a mesh by extension: .ply (ASCII or binary little-endian), .obj, .stl (ASCII or binary).
/// Polygons are fan-triangulated.
Result<TriangleMesh> ReadMesh(const std::filesystem::path& path);
/// Writes a mesh by extension: .ply (binary little-endian), .obj, .stl (binary).
Status WriteMesh(const std::filesystem::path& path, const TriangleMesh& mesh);

/// Runs `write(tmp)` on a temporary path beside `target`, then renames tmp to target. If writing fails
/// (returns a failed Status or throws), the temporary is removed and the target is left untouched.
Status WriteAtomically(const std::filesystem::path& target,
                       const std::function<Status(const std::filesystem::path& tmp)>& write);
/// Writes text to a file atomically.
Status WriteTextFile(const std::filesystem::path& path, const std::string& text);
/// Reads a whole text file.
Result<std::string> ReadTextFile(const std::filesystem::path& path);

}  // namespace s2g::core
