#include "trainer/n_step.h"

#include <stdexcept>
#include <utility>

namespace uavcr::trainer {

NStepWindow::NStepWindow(int n, double gamma, bool every_agent)
    : n_(n), gamma_(gamma), every_agent_(every_agent) {
  if (n < 1) throw std::invalid_argument("n-step returns need n >= 1");
}

void NStepWindow::Push(Transition t) {
  Pending p;
  // -0.0, so that the first reward is kept as it is, its sign of zero included (n = 1 stores
  // the one-step transition bit for bit).
  p.returns.assign(t.num_agents, -0.0);
  p.alive.assign(t.num_agents, 1);
  p.t = std::move(t);
  pending_.push_back(std::move(p));
}

void NStepWindow::Step(const std::vector<double>& rewards, std::span<const float> next_features,
                       const std::vector<uint8_t>& next_advised, bool done,
                       std::vector<Transition>* complete) {
  for (Pending& p : pending_) {
    bool any_alive = false;
    for (int i = 0; i < p.t.num_agents; ++i) {
      if (every_agent_ || p.alive[i]) p.returns[i] += p.discount * rewards[i];
      if (!next_advised[i]) p.alive[i] = 0;
      any_alive = any_alive || p.alive[i];
    }
    ++p.steps;
    p.discount *= gamma_;
    // Nothing more to collect or to bootstrap from: complete now, as with k = n.
    if (!any_alive && !every_agent_) p.steps = n_;
  }
  // The oldest are the first to be complete: a window is at most n long.
  while (!pending_.empty() && (done || pending_.front().steps >= n_)) {
    Pending& p = pending_.front();
    Transition& t = p.t;
    t.rewards.assign(p.returns.begin(), p.returns.end());
    t.next_obs.assign(next_features.begin(), next_features.end());
    t.next_mask = p.alive;
    t.done = done;
    complete->push_back(std::move(t));
    pending_.pop_front();
  }
}

}  // namespace uavcr::trainer
