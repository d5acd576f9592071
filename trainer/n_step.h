// n-step returns for the DGN's transitions (Sutton and Barto, "Reinforcement Learning", §7.1;
// one of the parts of Hessel et al., "Rainbow"): a transition from step t is stored with
// R_i = r_t,i + gamma r_t+1,i + ... + gamma^(k-1) r_t+k-1,i and O' = O_t+k, and the learner
// bootstraps with gamma^n. A penalty several decisions after the choice that caused it then
// reaches that choice in one update instead of n.
//
// Per agent, as the one-step transition has it: an agent's return stops at the first step
// after t at which it is no longer advised (its sub-episode is over; SPEC §8), and it
// bootstraps from O' only if it was advised at every step t+1 .. t+n (next_mask). With
// `every_agent` (the paper's --bootstrap-unadvised) every agent collects all k rewards. k is n
// unless the episode ends first (done: no bootstrap) or no agent is left to bootstrap. With
// n = 1 a transition is the one-step transition, bit for bit.
//
// Not thread-safe.
#ifndef UAVCR_TRAINER_N_STEP_H_
#define UAVCR_TRAINER_N_STEP_H_

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "trainer/replay_buffer.h"

namespace uavcr::trainer {

class NStepWindow {
 public:
  // n >= 1 (std::invalid_argument otherwise).
  NStepWindow(int n, double gamma, bool every_agent);

  // The transition of the step about to be taken, its observation half filled (num_agents,
  // obs, adjacency, actions, mask, taught).
  void Push(Transition t);
  // What the step gave: every agent's reward, the next observation's features (num_agents x
  // obs_dim) and advised flags, and whether the episode is over. Transitions it completes are
  // appended to `complete`, oldest first; after `done` the window is empty.
  void Step(const std::vector<double>& rewards, std::span<const float> next_features,
            const std::vector<uint8_t>& next_advised, bool done, std::vector<Transition>* complete);

  int pending() const { return static_cast<int>(pending_.size()); }

 private:
  struct Pending {
    Transition t;
    std::vector<double> returns;  // per agent, so far
    std::vector<uint8_t> alive;   // per agent: advised at every step after t so far (it
                                  // collects rewards, unless every_agent, only while alive)
    int steps = 0;                // rewards collected
    double discount = 1.0;        // gamma^steps
  };

  int n_;
  double gamma_;
  bool every_agent_;
  std::deque<Pending> pending_;
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_N_STEP_H_
