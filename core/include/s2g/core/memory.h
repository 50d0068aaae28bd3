#pragma once
/// Process-wide allocator settings of the programs (the s2g command and the benchmarks).

namespace s2g::core {

/// Keeps freed scan-sized buffers (a few MB each) in the heap instead of returning them to the
/// system: otherwise every scan or model pays thousands of page faults to map fresh memory again,
/// which tripled the Kinect's scan time in `s2g bench scan` on tabletop/mixed. Call once, first.
void KeepFreedBuffers();

}  // namespace s2g::core
