#pragma once
/// The XDMF file beside a trajectory (RUN.h5 -> RUN.xdmf), so that ParaView and VisIt open runs:
/// a temporal collection with one point set per frame, whose coordinates (X_Y), theta and
/// heading vector (cos theta, sin theta, 0, an XDMF function of theta) are hyperslabs of
/// /frames/x, /frames/y and /frames/theta (no data copied), and, where an analysis is given, the
/// cluster labels (a hyperslab of its /clusters/labels). Each frame's hyperslabs name the
/// datasets as (frame + 1) x N, which stays true as frames are appended.
///
/// XDMF version 2: ParaView's "Xdmf Reader" (XDMFReader) reads it; its Xdmf3 readers, which
/// ParaView takes for .xdmf and .xmf, crash on point coordinates given by hyperslabs (ParaView
/// 5.11, tested). So a link RUN.xdmf2 -> RUN.xdmf goes beside it: ParaView opens .xdmf2 with its
/// Xdmf Reader alone, without asking (python/tests/test_xdmf.py).
#include <cstdint>
#include <stdexcept>
#include <string>

namespace shoal {

/// RUN.h5 -> RUN.xdmf (any other name gets .xdmf appended).
std::string xdmf_path(const std::string& trajectory);

/// (Re)writes the XDMF beside a trajectory, under a temporary name renamed into place: every
/// complete frame or, with an analysis file, the analysed frames with their cluster labels; and
/// links RUN.xdmf2 to it where no RUN.xdmf2 is there.
/// Data files are named relative to the XDMF's folder as "./NAME" (Xdmf2 drops a leading byte
/// that is not ASCII); a name with ':' cannot be given to Xdmf2 at all.
/// Throws TrajectoryError (bad trajectory), std::invalid_argument (an analysis that is not of this
/// trajectory, a name with ':') or std::runtime_error (cannot write).
void write_xdmf(const std::string& trajectory, const std::string& analysis = {});

/// What `shoal run` calls: write_xdmf, or after a frame was appended (frame `index` at `time` of
/// N swimmers) that frame added in place where the XDMF ends with frame index - 1 (else
/// rewritten). A failure warns on stderr and leaves the run going: the trajectory is the data.
void refresh_xdmf(const std::string& trajectory) noexcept;
void add_frame_to_xdmf(const std::string& trajectory, std::int64_t index, double time,
                       std::int64_t N) noexcept;

}  // namespace shoal
