// n-step returns (trainer/n_step.h): the returns and bootstrap masks of hand-made reward
// sequences, agents whose sub-episode ends, the episode's end, and n = 1 as the one-step
// transition.
#include "trainer/n_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace uavcr::trainer {
namespace {

// A transition of two agents whose observation is {tag, tag}.
Transition At(float tag, std::vector<uint8_t> mask = {1, 1}) {
  Transition t;
  t.num_agents = 2;
  t.obs = {tag, tag};
  t.actions = {0, 2};
  t.adjacency = {1, 1, 1, 1};
  t.mask = std::move(mask);
  return t;
}

std::vector<float> Obs(float tag) { return {tag, tag}; }

TEST(NStep, ThreeStepReturnsBootstrapFromThreeStepsOn) {
  NStepWindow w(3, 0.5, false);
  std::vector<Transition> out;
  // Rewards per step: agent 0 gets 1, 2, 4, 8, ...; agent 1 gets -1 each step.
  double r0 = 1.0;
  for (int step = 0; step < 4; ++step) {
    w.Push(At(static_cast<float>(step)));
    w.Step({r0, -1.0}, Obs(step + 1.0f), {1, 1}, false, &out);
    r0 *= 2.0;
  }
  // Steps 0 and 1 are complete (3 rewards each); 2 and 3 wait for more.
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(w.pending(), 2);
  EXPECT_EQ(out[0].obs, Obs(0.0f));
  EXPECT_DOUBLE_EQ(out[0].rewards[0], 1.0 + 0.5 * 2.0 + 0.25 * 4.0);
  EXPECT_DOUBLE_EQ(out[0].rewards[1], -1.0 - 0.5 - 0.25);
  EXPECT_EQ(out[0].next_obs, Obs(3.0f));
  EXPECT_EQ(out[0].next_mask, (std::vector<uint8_t>{1, 1}));
  EXPECT_FALSE(out[0].done);
  EXPECT_DOUBLE_EQ(out[1].rewards[0], 2.0 + 0.5 * 4.0 + 0.25 * 8.0);
  EXPECT_EQ(out[1].next_obs, Obs(4.0f));
  // The episode ends: both pending transitions complete with what they have, no bootstrap.
  out.clear();
  w.Step({16.0, -1.0}, Obs(5.0f), {1, 1}, true, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(w.pending(), 0);
  EXPECT_EQ(out[0].obs, Obs(2.0f));
  EXPECT_DOUBLE_EQ(out[0].rewards[0], 4.0 + 0.5 * 8.0 + 0.25 * 16.0);
  EXPECT_EQ(out[1].obs, Obs(3.0f));
  EXPECT_DOUBLE_EQ(out[1].rewards[0], 8.0 + 0.5 * 16.0);
  EXPECT_TRUE(out[0].done);
  EXPECT_TRUE(out[1].done);
}

// An agent no longer advised ends its return there and does not bootstrap; the other goes on.
TEST(NStep, AnAgentsReturnStopsWhenItIsNoLongerAdvised) {
  NStepWindow w(3, 0.5, false);
  std::vector<Transition> out;
  w.Push(At(0.0f));
  w.Step({1.0, 1.0}, Obs(1.0f), {1, 0}, false, &out);  // agent 1 leaves after step 0
  w.Push(At(1.0f, {1, 0}));
  w.Step({1.0, 100.0}, Obs(2.0f), {1, 0}, false, &out);
  w.Push(At(2.0f, {1, 0}));
  w.Step({1.0, 100.0}, Obs(3.0f), {1, 0}, false, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].rewards[0], 1.75);
  EXPECT_DOUBLE_EQ(out[0].rewards[1], 1.0);  // its own step's reward only
  EXPECT_EQ(out[0].next_mask, (std::vector<uint8_t>{1, 0}));
  // --bootstrap-unadvised: every agent collects every reward (the mask stays as advised).
  NStepWindow all(3, 0.5, true);
  out.clear();
  all.Push(At(0.0f));
  all.Step({1.0, 1.0}, Obs(1.0f), {1, 0}, false, &out);
  all.Step({1.0, 100.0}, Obs(2.0f), {1, 0}, false, &out);
  all.Step({1.0, 100.0}, Obs(3.0f), {1, 0}, false, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].rewards[1], 1.0 + 50.0 + 25.0);
  EXPECT_EQ(out[0].next_mask, (std::vector<uint8_t>{1, 0}));
}

// When no agent is left to bootstrap, the transition is complete at once: a decision without
// any advised UAV stores nothing and keeps nothing waiting.
TEST(NStep, ATransitionWithNoAgentLeftIsCompleteAtOnce) {
  NStepWindow w(5, 0.9, false);
  std::vector<Transition> out;
  w.Push(At(0.0f));
  w.Step({-2.0, -3.0}, Obs(1.0f), {0, 0}, false, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(w.pending(), 0);
  EXPECT_EQ(out[0].rewards, (std::vector<float>{-2.0f, -3.0f}));
  EXPECT_EQ(out[0].next_mask, (std::vector<uint8_t>{0, 0}));
  EXPECT_FALSE(out[0].done);
}

// n = 1 is the one-step transition: the step's reward, the next observation and advised flags.
TEST(NStep, OneStepIsTheOneStepTransition) {
  NStepWindow w(1, 0.96, false);
  std::vector<Transition> out;
  w.Push(At(7.0f));
  w.Step({0.25, -0.5}, Obs(8.0f), {0, 1}, false, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].obs, Obs(7.0f));
  EXPECT_EQ(out[0].rewards, (std::vector<float>{0.25f, -0.5f}));
  EXPECT_EQ(out[0].next_obs, Obs(8.0f));
  EXPECT_EQ(out[0].next_mask, (std::vector<uint8_t>{0, 1}));
  EXPECT_EQ(out[0].actions, (std::vector<uint8_t>{0, 2}));
  EXPECT_EQ(w.pending(), 0);
  // A reward of -0 (no deviation, no conflict) is kept with its sign.
  out.clear();
  w.Push(At(9.0f));
  w.Step({-0.0, 0.0}, Obs(10.0f), {1, 1}, false, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(std::signbit(out[0].rewards[0]));
  EXPECT_FALSE(std::signbit(out[0].rewards[1]));
  EXPECT_THROW(NStepWindow(0, 0.96, false), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr::trainer
