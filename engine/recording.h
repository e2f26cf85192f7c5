// Transition recording for PPN training: the labels a search tree leaves behind.
#pragma once

#include <vector>

#include "engine/search.h"
#include "nets/push_data.h"
#include "sim/renderer.h"

namespace engine {

/// One record per edge of `tree` that was tried: searched edges carry Q (mean of the best
/// rules.qM() rewards), the best reward and N(s, a); rejected edges are marked NoMotion (the
/// push met nothing) or Rejected. The observation of each parent state is rendered for its
/// mask.
std::vector<nets::PushRecord> recordTree(const Tree& tree, const SearchRules& rules,
                                         const sim::Renderer& renderer, int scene, int target);

}  // namespace engine
