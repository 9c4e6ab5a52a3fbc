#pragma once
// Identification without a known pose, inside one window of a take (a few
// seconds): seeds first (segments found by their own shape), then the other
// segments down and up the tree from placed neighbours. Tracks it labels get
// the window's middle as their anchor.

#include <cstdint>
#include <optional>
#include <span>

#include "labelling_workspace.h"
#include "opticap/triangulate/label_tracks.h"
#include "opticap/triangulate/labelling_template.h"
#include "template_geometry.h"

namespace opticap::triangulate {

struct IdentificationWindow {
  std::int64_t first = 0;
  std::int64_t end = 0;  // one past the last frame
};

// The window of `length` frames, overlapping none of `used`, where the most
// usable tracks (unlabelled ones, once some are labelled) are seen through
// most of it, moving ones preferred. nullopt when no window has an
// unlabelled usable track.
std::optional<IdentificationWindow> ChooseIdentificationWindow(const LabellingWorkspace& workspace,
                                                               std::span<const IdentificationWindow> used,
                                                               std::int64_t length);

// Labels unlabelled tracks of `window` against the template. `scale` (the
// subject's size against the template's) is estimated from the seeds when
// it is not yet known (≤ 0) and used as it is otherwise.
void IdentifyInWindow(const LabellingTemplate& labelling_template, const TemplateGeometry& geometry,
                      const IdentificationWindow& window, const LabellingOptions& options,
                      LabellingWorkspace& workspace, double& scale);

}  // namespace opticap::triangulate
