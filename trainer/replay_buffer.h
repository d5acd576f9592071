// Experience replay of the DGN (SPEC §8): tuples (O, A, O', R, C, done, mask) with a
// variable number of agents, kept in a ring of fixed capacity and sampled uniformly with
// the trainer's own generator (reproducible, independent of LibTorch's).
#ifndef UAVCR_TRAINER_REPLAY_BUFFER_H_
#define UAVCR_TRAINER_REPLAY_BUFFER_H_

#include <cstdint>
#include <random>
#include <vector>

namespace uavcr::trainer {

struct Transition {
  int num_agents = 0;
  std::vector<float> obs;          // N x obs_dim, row-major
  std::vector<float> next_obs;     // N x obs_dim: O_t+k, k steps on (1 but with n-step
                                   // returns, trainer/n_step.h)
  std::vector<uint8_t> adjacency;  // N x N, C_t with self loops (used for O and O')
  std::vector<uint8_t> actions;    // N
  std::vector<float> rewards;      // N: r_t, or the n-step return
  std::vector<uint8_t> mask;       // N: advised at t (enters the loss)
  std::vector<uint8_t> next_mask;  // N: advised at every step t + 1 .. t + k
  bool done = false;
  // N, or empty (none): the action is a teacher's, chosen over what the network proposed
  // (TrainOptions::teacher); the large-margin loss pulls the network toward it.
  std::vector<uint8_t> taught;
  // N, or empty: the teacher's actions where they are not the flown ones (the network flew
  // its own and the teacher only labelled them: TrainOptions::student_flies). The margin
  // loss pulls toward labels[i] on taught rows; empty, toward actions[i].
  std::vector<uint8_t> labels;
};

// A sampled minibatch padded to the largest N of the batch. Padding agents have only their
// self loop in the adjacency and mask 0.
struct Batch {
  int size = 0;
  int max_agents = 0;
  int obs_dim = 0;
  std::vector<float> obs;        // B x N x obs_dim
  std::vector<float> next_obs;   // B x N x obs_dim
  std::vector<float> adjacency;  // B x N x N
  std::vector<int64_t> actions;  // B x N
  std::vector<float> rewards;    // B x N
  std::vector<float> mask;       // B x N
  std::vector<float> next_mask;  // B x N
  std::vector<float> not_done;   // B
  std::vector<float> taught;     // B x N
  std::vector<int64_t> labels;   // B x N: the margin loss's action (actions unless labelled)
};

class ReplayBuffer {
 public:
  ReplayBuffer(int capacity, int obs_dim);

  void Add(Transition t);
  int size() const { return static_cast<int>(items_.size()); }
  int capacity() const { return capacity_; }
  int obs_dim() const { return obs_dim_; }
  void Clear();

  // Uniform with replacement; precondition size() > 0. Reuses *batch's storage.
  void Sample(int batch_size, std::mt19937_64& rng, Batch* batch) const;

 private:
  int capacity_;
  int obs_dim_;
  std::vector<Transition> items_;
  int next_ = 0;
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_REPLAY_BUFFER_H_
