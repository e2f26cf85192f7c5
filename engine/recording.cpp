#include "engine/recording.h"

namespace engine {

std::vector<nets::PushRecord> recordTree(const Tree& tree, const SearchRules& rules,
                                         const sim::Renderer& renderer, int scene, int target) {
  std::vector<nets::PushRecord> out;
  sim::Observation obs;
  for (int i = 0; i < tree.size(); ++i) {
    const Node& p = tree.node(i);
    if (p.num_children == 0 || p.status != Node::Status::Expanded || !p.state.valid()) continue;
    bool rendered = false;
    for (int c = p.first_child; c < p.first_child + p.num_children; ++c) {
      const Node& ch = tree.node(c);
      nets::PushRecord r;
      if (ch.status == Node::Status::Invalid) {
        r.kind = ch.reject == Node::Reject::NoMotion ? nets::PushRecord::NoMotion
                                                     : nets::PushRecord::Rejected;
      } else if (ch.status == Node::Status::Expanded && ch.results_seen > 0) {
        r.kind = nets::PushRecord::Searched;
        r.q = static_cast<float>(meanBestM(ch.results, rules.qM()));
        r.q_max = ch.results.front();
        r.visits = ch.visits;
      } else {
        continue;  // never tried
      }
      if (!rendered) renderer.render(p.state, obs), rendered = true;
      r.row = ch.push.start.row;
      r.col = ch.push.start.col;
      r.angle = static_cast<float>(ch.push.angle);
      r.object = ch.push.object;
      r.depth = p.depth;
      r.state_hash = p.state.hash();
      r.scene = scene;
      r.target = target;
      r.mask = obs.mask;
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace engine
