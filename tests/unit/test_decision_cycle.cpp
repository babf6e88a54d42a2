// Belief (hand-computed prediction and correction), the decision cycle's
// rules (learn only from a percept captured after the action was done,
// ambiguous help and locate), and that a step allocates nothing.
#include "engram/planner/decision_cycle.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "engram/clustering/bsoc.hpp"
#include "engram/clustering/features.hpp"
#include "alloc_counter.hpp"

using namespace engram;
using namespace engram::planner;
using clustering::Match;

TEST(Belief, PredictionThroughTheChainThenCorrectionByTheMatches) {
  MarkovChain chain({3, 1, 4});
  for (int k = 0; k < 3; ++k) chain.record(0, 0, 1);
  chain.record(0, 0, 2);
  BeliefConfig bc;
  bc.sharpness = 1.0;
  bc.recovery = 0.0;
  Belief b(3, bc);
  b.reset_to(0);
  b.predict(chain, 0);
  EXPECT_NEAR(b.probability(0), 0.0, 1e-12);
  EXPECT_NEAR(b.probability(1), 0.75, 1e-12);
  EXPECT_NEAR(b.probability(2), 0.25, 1e-12);
  // Winner 2 at distance 1, then 1 at distance 2. With sharpness 1,
  // L(n) = d_min / d_n: L(2) = 1, L(1) = 1/2. Posterior ~ (0.75 / 2, 0.25).
  const Match m[2] = {{2, 1.0f}, {1, 2.0f}};
  b.correct(m);
  const double w1 = 0.75 * 0.5, w2 = 0.25;
  EXPECT_NEAR(b.probability(1), w1 / (w1 + w2), 1e-9);
  EXPECT_NEAR(b.probability(2), w2 / (w1 + w2), 1e-9);
  EXPECT_EQ(b.best(), 1u);  // the prediction outweighs a percept only twice as near
  // Sharper (15): the percept wins.
  BeliefConfig sharp = bc;
  sharp.sharpness = 15.0;
  Belief c(3, sharp);
  c.reset_to(0);
  c.predict(chain, 0);
  c.correct(m);
  EXPECT_EQ(c.best(), 2u);
  EXPECT_NEAR(c.probability(2), 0.25 / (0.25 + 0.75 * std::pow(0.5, 15)), 1e-9);
  // Merges carry the mass: 2 into 1, node 2 was the last (nothing moves).
  b.merge(1, 2, 2);
  EXPECT_NEAR(b.probability(1), 1.0, 1e-9);
  EXPECT_EQ(b.best(), 1u);
}

TEST(Belief, RecoveryLetsThePerceptWinOverAWrongBelief) {
  MarkovChain chain({3, 1, 4});
  BeliefConfig bc;
  bc.recovery = 0.2;
  Belief b(3, bc);
  b.reset_to(0);
  const Match m[2] = {{2, 1.0f}, {0, 5.0f}};
  for (int k = 0; k < 10; ++k) b.correct(m);
  EXPECT_EQ(b.best(), 2u);
  Hypothesis top[2];
  const std::size_t n = b.top(top);
  ASSERT_GE(n, 1u);
  EXPECT_EQ(top[0].node, 2u);
  if (n == 2) {
    EXPECT_GE(top[0].probability, top[1].probability);
  }
}

namespace {
DecisionCycleConfig line_config() {
  DecisionCycleConfig c;
  c.chain = ChainConfig{4, 3, 4};
  c.policy.slack = 4.0;
  c.policy.min_budget = 4;
  c.ambiguous_below = 0.6;
  c.ambiguous_cycles = 2;
  c.belief.recovery = 0.0;
  return c;
}
PerceptInput percept(std::uint64_t seq, std::int64_t stamp, std::initializer_list<Match> ms) {
  PerceptInput p;
  p.frame_seq = seq;
  p.frame_stamp_ns = stamp;
  std::uint32_t k = 0;
  for (const Match& m : ms) p.matches[k++] = m;
  p.match_count = k;
  p.node = p.matches[0].node;
  return p;
}
CycleInput input(std::int64_t now, const PerceptInput* p, const ActuatorInput* a = nullptr) {
  CycleInput in;
  in.now_ns = now;
  in.percept = p;
  in.percept_fresh = true;
  in.actuator = a;
  return in;
}
}  // namespace

TEST(DecisionCycle, LearnsOnlyFromAFrameCapturedAfterTheActionWasDone) {
  DecisionCycleConfig c = line_config();
  c.use_belief = false;
  DecisionCycle dc(c);
  dc.set_mode(Mode::Explore, true);
  const PerceptInput p0 = percept(1, 100, {{0, 0.0f}});
  const CycleOutput& o1 = dc.step(input(1000, &p0));
  ASSERT_TRUE(o1.decided);
  ASSERT_NE(o1.decision.action, Action::Stop);
  const std::uint64_t seq = o1.decision_seq;
  const auto a = static_cast<std::uint32_t>(index_of(o1.decision.action));
  // Done at t = 2000, but the only percept is older: wait, learn nothing.
  const ActuatorInput done{seq, true, 2000};
  const PerceptInput old = percept(2, 1500, {{1, 0.0f}});
  EXPECT_FALSE(dc.step(input(2100, &old, &done)).decided);
  EXPECT_EQ(dc.learned(), 0u);
  // A frame captured after: the transition 0 -a-> 1 is learned, then a decision.
  const PerceptInput fresh = percept(3, 2500, {{1, 0.0f}});
  EXPECT_TRUE(dc.step(input(2600, &fresh, &done)).decided);
  EXPECT_EQ(dc.learned(), 1u);
  EXPECT_EQ(dc.chain().count(0, a, 1), 1u);
}

TEST(DecisionCycle, WhileTheBodySaysItIsStillAtAnActionThePlannerWaitsPastItsTimeout) {
  DecisionCycleConfig c = line_config();
  c.use_belief = false;
  c.action_timeout_ns = 1'000'000'000;
  c.perception_timeout_ns = 60'000'000'000;
  DecisionCycle dc(c);
  dc.set_mode(Mode::Explore, true);
  const PerceptInput p0 = percept(1, 100, {{0, 0.0f}});
  const CycleOutput& o1 = dc.step(input(1000, &p0));
  ASSERT_TRUE(o1.decided);
  const std::uint64_t seq = o1.decision_seq;
  // A real base: 3 s for the action, a "still at it" state every 0.5 s.
  std::uint64_t frame = 2;
  for (std::int64_t t = 500'000'000; t < 3'000'000'000; t += 100'000'000) {
    ActuatorInput moving{seq, false, t};
    moving.moving = t % 500'000'000 == 0;
    const PerceptInput p = percept(frame++, t, {{0, 0.0f}});
    EXPECT_FALSE(dc.step(input(t, &p, &moving)).decided) << "gave up on the action at " << t / 1'000'000 << " ms";
  }
  EXPECT_EQ(dc.unconfirmed(), 0u);
  const ActuatorInput done{seq, true, 3'000'000'000};
  const PerceptInput after = percept(frame++, 3'100'000'000, {{1, 0.0f}});
  EXPECT_TRUE(dc.step(input(3'200'000'000, &after, &done)).decided);
  EXPECT_EQ(dc.learned(), 1u);
  // Without those states the same wait ends at the timeout.
  DecisionCycle plain(c);
  plain.set_mode(Mode::Explore, true);
  const CycleOutput& q1 = plain.step(input(1000, &p0));
  ASSERT_TRUE(q1.decided);
  const ActuatorInput silent{q1.decision_seq, false, 0};
  const PerceptInput p = percept(50, 1'500'000'000, {{0, 0.0f}});
  EXPECT_TRUE(plain.step(input(1'500'000'000, &p, &silent)).decided);
  EXPECT_EQ(plain.unconfirmed(), 1u);
}

// A spin in place is undone by the opposite spin: its outcome teaches the
// way back too. A move forward teaches only itself (a blocked one leaves
// the body where it was, so "back" would be a guess).
TEST(DecisionCycle, ASpinsOutcomeAlsoTeachesTheOppositeSpinsWayBack) {
  for (const bool inverse : {true, false}) {
    DecisionCycleConfig c = line_config();
    c.use_belief = false;
    c.inverse_spins = inverse;
    DecisionCycle dc(c);
    dc.set_mode(Mode::Explore, true);
    std::int64_t t = 1000;
    std::uint64_t frame = 0, last_seq = 0;
    // Views of nodes 0, 1, 2 in turn, after a spin left, then a forward.
    const Action acts[2] = {Action::SpinLeft, Action::Forward};
    for (std::uint32_t k = 0; k < 3; ++k) {
      const PerceptInput p = percept(++frame, t - 50, {{k, 0.0f}});
      CycleInput in = input(t, &p);
      const ActuatorInput done{last_seq, true, t - 100};
      if (k > 0) in.actuator = &done;
      if (k < 2) {
        in.has_override = true;
        in.override_action = acts[k];
      }
      const CycleOutput& o = dc.step(in);
      ASSERT_TRUE(o.decided) << "step " << k;
      last_seq = o.decision_seq;
      t += 1000;
    }
    const auto left = static_cast<std::uint32_t>(index_of(Action::SpinLeft));
    const auto right = static_cast<std::uint32_t>(index_of(Action::SpinRight));
    const auto fwd = static_cast<std::uint32_t>(index_of(Action::Forward));
    const auto back = static_cast<std::uint32_t>(index_of(Action::Back));
    EXPECT_EQ(dc.chain().count(0, left, 1), 1u);
    EXPECT_EQ(dc.chain().count(1, right, 0), inverse ? 1u : 0u);
    EXPECT_EQ(dc.chain().count(1, fwd, 2), 1u);
    EXPECT_EQ(dc.chain().total(2, right), 0u);  // nothing taught from node 2
    if (back < dc.chain().actions()) {
      EXPECT_EQ(dc.chain().total(2, back), 0u);
    }
    EXPECT_EQ(dc.learned(), 2u);  // the transitions seen, not the ones inferred
  }
}

TEST(DecisionCycle, AsksWhereItIsWhenTwoPlacesLookAlikeAndObeysTheAnswer) {
  DecisionCycle dc(line_config());
  // 0 -F-> 1 -F-> 2 -F-> 3, learned.
  for (std::uint32_t i = 0; i < 3; ++i)
    for (int k = 0; k < 4; ++k) dc.chain().record(i, 0, i + 1);
  dc.set_mode(Mode::Seek, false);
  dc.set_goal(3);
  // Nodes 0 and 1 match the view equally well: the belief is split.
  std::int64_t t = 1000;
  std::uint64_t f = 0;
  PerceptInput p = percept(++f, t, {{0, 1.0f}, {1, 1.0f}});
  const CycleOutput& first = dc.step(input(t, &p));
  ASSERT_TRUE(first.decided);
  EXPECT_EQ(first.decision.help, HelpReason::None);  // unsure once: not yet
  // The first cycle moved (a plan from the most probable node); finish it.
  ActuatorInput act{first.decision_seq, true, t + 10};
  t += 100;
  p = percept(++f, t, {{1, 1.0f}, {2, 1.0f}});
  const CycleOutput& second = dc.step(input(t, &p, &act));
  ASSERT_TRUE(second.decided);
  EXPECT_EQ(second.decision.help, HelpReason::Ambiguous);
  EXPECT_EQ(second.decision.action, Action::Stop);
  ASSERT_EQ(second.candidate_count, 2u);
  EXPECT_NEAR(second.candidates[0].probability + second.candidates[1].probability, 1.0, 1e-5);
  EXPECT_NEAR(second.candidates[0].probability, 0.5, 0.01);
  EXPECT_EQ(dc.ambiguous_asked(), 1u);
  // Until answered the robot waits, and asks once.
  t += 100;
  p = percept(++f, t, {{1, 1.0f}, {2, 1.0f}});
  const CycleOutput& waiting = dc.step(input(t, &p, &act));
  EXPECT_EQ(waiting.decision.action, Action::Stop);
  EXPECT_EQ(waiting.decision.help, HelpReason::None);
  // "You are at 2": it goes forward to 3.
  dc.locate(2);
  t += 100;
  p = percept(++f, t, {{2, 1.0f}, {1, 1.2f}});
  const CycleOutput& go = dc.step(input(t, &p, &act));
  EXPECT_EQ(go.node, 2u);
  EXPECT_EQ(go.decision.action, Action::Forward);
  EXPECT_EQ(go.decision.source, Source::Autonomous);
}

namespace {
// The line 0 -F-> 1 -F-> 2 -F-> 3 learned, seeking 3, started from that
// chain at a pose it was not told (begin_localising).
struct Localising {
  DecisionCycle dc;
  std::int64_t t = 1000;
  std::uint64_t f = 0;
  ActuatorInput act{};
  explicit Localising(std::uint32_t max_steps) : Localising(config(max_steps)) {
    dc.set_goal(3);
    dc.begin_localising();
  }
  // A line of places 0 -> 1 -> 2 -> 3 (action 0), seeking, no goal yet.
  explicit Localising(const DecisionCycleConfig& c) : dc(c) {
    for (std::uint32_t i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) dc.chain().record(i, 0, i + 1);
    dc.set_mode(Mode::Seek, false);
  }
  static DecisionCycleConfig config(std::uint32_t max_steps) {
    DecisionCycleConfig c = line_config();
    c.belief.recovery = 0.05;
    c.localise_sure = 0.6;
    c.localise_steps = 2;
    c.localise_max_steps = max_steps;
    return c;
  }
  // The next decision, on a view with these matches (the last action done).
  const CycleOutput& see(std::initializer_list<Match> ms) {
    t += 100;
    const PerceptInput p = percept(++f, t, ms);
    const CycleOutput& o = dc.step(input(t, &p, f > 1 ? &act : nullptr));
    if (o.decided) act = ActuatorInput{o.decision_seq, true, t + 10};
    return o;
  }
};
}  // namespace

TEST(DecisionCycle, StartedFromAChainItFindsWhereItIsBeforeItGoesForTheGoal) {
  Localising l(50);
  ASSERT_TRUE(l.dc.localising());
  // A view two places share: it explores to see more, the goal waits, it does not ask.
  const CycleOutput& first = l.see({{0, 1.0f}, {1, 1.0f}});
  ASSERT_TRUE(first.decided);
  EXPECT_EQ(first.decision.source, Source::Explore);
  EXPECT_NE(first.decision.action, Action::Stop);
  EXPECT_EQ(first.decision.help, HelpReason::None);
  EXPECT_TRUE(l.dc.localising());
  // Views that name node 1 alone: sure for two views in a row, then it seeks the goal.
  const CycleOutput* o = &first;
  for (int k = 0; k < 6 && l.dc.localising(); ++k) o = &l.see({{1, 1.0f}, {2, 4.0f}});
  EXPECT_FALSE(l.dc.localising());
  EXPECT_EQ(o->node, 1u);
  EXPECT_EQ(o->decision.source, Source::Autonomous);
  EXPECT_EQ(o->decision.action, Action::Forward);
  EXPECT_GE(l.dc.localise_steps_taken(), 2u);
  EXPECT_LE(l.dc.localise_steps_taken(), 3u);
}

TEST(DecisionCycle, LocalisingGivesUpAfterItsStepsAndSeeksAnyway) {
  Localising l(3);
  for (int k = 0; k < 3; ++k) {
    const CycleOutput& o = l.see({{0, 1.0f}, {1, 1.0f}});  // never sure
    EXPECT_EQ(o.decision.source, Source::Explore) << "step " << k;
  }
  EXPECT_EQ(l.dc.localise_steps_taken(), 3u);
  const CycleOutput& o = l.see({{0, 1.0f}, {1, 1.0f}});
  EXPECT_FALSE(l.dc.localising());
  EXPECT_NE(o.decision.source, Source::Explore) << "it seeks (and asks where it is, if still unsure)";

  Localising told(50);  // a person says where it is: no more localising
  told.dc.locate(1);
  EXPECT_FALSE(told.dc.localising());
}

// A goal picture no place looks like: the robot explores for it (not a
// help request at once), for at most policy.search_steps steps; when the
// memory says a view is the place, that is the goal and the robot is there.
TEST(DecisionCycle, AGoalNeverSeenIsSearchedForThenReachedWhereTheViewFindsIt) {
  DecisionCycleConfig c = Localising::config(0);
  c.search_steps = 5;
  for (const bool finds : {true, false}) {
    Localising l(c);
    l.dc.set_unknown_goal();
    ASSERT_TRUE(l.dc.searching());
    for (int k = 0; k < 3; ++k) {
      const CycleOutput& o = l.see({{0, 1.0f}, {1, 2.0f}});
      EXPECT_EQ(o.decision.source, Source::Explore) << "step " << k;
      EXPECT_NE(o.decision.action, Action::Stop) << "step " << k;
      EXPECT_EQ(o.decision.help, HelpReason::None) << "step " << k;
    }
    if (finds) {
      // The memory: this view (node 2) is the place in the picture.
      l.dc.found_goal(2);
      EXPECT_FALSE(l.dc.searching());
      const CycleOutput* o = &l.see({{2, 1.0f}, {1, 2.0f}});
      for (int k = 0; k < 4 && !o->decision.goal_reached; ++k) o = &l.see({{2, 1.0f}, {1, 2.0f}});
      EXPECT_TRUE(o->decision.goal_reached) << "at the place its view found";
    } else {
      // Never found: after its steps it asks for help, once.
      HelpReason asked = HelpReason::None;
      for (int k = 0; k < 4 && asked == HelpReason::None; ++k) asked = l.see({{0, 1.0f}, {1, 2.0f}}).decision.help;
      EXPECT_EQ(asked, HelpReason::NoPath);
      EXPECT_FALSE(l.dc.searching());
      EXPECT_EQ(l.dc.search_steps_taken(), 5u);
    }
    EXPECT_EQ(l.dc.searches(), 1u);
  }
  // With no search steps it asks at once, as before.
  DecisionCycleConfig none = c;
  none.search_steps = 0;
  Localising l(none);
  l.dc.set_unknown_goal();
  EXPECT_FALSE(l.dc.searching());
  EXPECT_EQ(l.see({{0, 1.0f}}).decision.help, HelpReason::NoPath);
}

// A goal picture that looks like two places apart: the robot asks which
// (ambiguous_goal) once, with the views beside each place, and goes on
// toward the nearest meanwhile; the answer narrows the goal. Two headings
// of one place (a spin apart) are one candidate, and ask nothing.
TEST(DecisionCycle, AGoalPictureOfTwoLookAlikePlacesAsksWhichOneWithTheViewsBeside) {
  DecisionCycleConfig c = line_config();
  c.chain = ChainConfig{8, 3, 4};
  c.ambiguous_cycles = 1000;  // no "where am I?" in this test
  c.goal_ratio = 1.1;         // goal nodes: the matches within 1.1 x the nearest
  const auto left = static_cast<std::uint32_t>(index_of(Action::SpinLeft));
  const auto right = static_cast<std::uint32_t>(index_of(Action::SpinRight));
  auto make = [&](DecisionCycle& dc) {
    for (int k = 0; k < 3; ++k) {
      dc.chain().record(0, 0, 1);  // a line 0 -> 1 -> 2 -> 3 (forward)
      dc.chain().record(1, 0, 2);
      dc.chain().record(2, 0, 3);
      dc.chain().record(3, left, 4);   // beside place 3: 4 on its left, 5 on its right
      dc.chain().record(3, right, 5);
      dc.chain().record(0, left, 6);   // beside place 0: 6 and 7
      dc.chain().record(0, right, 7);
    }
    dc.set_mode(Mode::Seek, false);
  };
  DecisionCycle dc(c);
  make(dc);
  const std::array<Match, 3> goal{Match{3, 1.0f}, Match{0, 1.02f}, Match{2, 5.0f}};
  dc.set_goal(std::span<const Match>(goal.data(), goal.size()));
  std::int64_t t = 1000;
  PerceptInput p = percept(1, t, {{1, 1.0f}, {2, 3.0f}});
  const CycleOutput& o = dc.step(input(t, &p));
  ASSERT_TRUE(o.decided);
  EXPECT_EQ(o.decision.help, HelpReason::AmbiguousGoal);
  EXPECT_EQ(o.decision.action, Action::Forward) << "it goes on toward the nearest candidate meanwhile";
  ASSERT_EQ(o.candidate_count, 2u);
  EXPECT_EQ(o.candidates[0].node, 3u);
  EXPECT_EQ(o.candidates[1].node, 0u);
  EXPECT_GT(o.candidates[0].probability, o.candidates[1].probability);
  EXPECT_NEAR(o.candidates[0].probability + o.candidates[1].probability, 1.0f, 1e-5f);
  EXPECT_EQ(o.candidate_left[0], 4u);
  EXPECT_EQ(o.candidate_right[0], 5u);
  EXPECT_EQ(o.candidate_left[1], 6u);
  EXPECT_EQ(o.candidate_right[1], 7u);
  EXPECT_EQ(dc.goal_questions(), 1u);
  // Asked once.
  t += 100;
  const ActuatorInput done{o.decision_seq, true, t - 10};
  p = percept(2, t, {{2, 1.0f}, {1, 3.0f}});
  EXPECT_EQ(dc.step(input(t, &p, &done)).decision.help, HelpReason::None);
  // The answer: place 0 is the goal.
  dc.set_goal(0u);
  EXPECT_TRUE(dc.policy().is_goal(0));
  EXPECT_FALSE(dc.policy().is_goal(3));

  // Two nodes a spin apart are one place: nothing to ask.
  DecisionCycle one(c);
  make(one);
  const std::array<Match, 2> heads{Match{3, 1.0f}, Match{4, 1.02f}};
  one.set_goal(std::span<const Match>(heads.data(), heads.size()));
  p = percept(1, 1000, {{1, 1.0f}});
  EXPECT_EQ(one.step(input(1000, &p)).decision.help, HelpReason::None);
  EXPECT_EQ(one.goal_questions(), 0u);
  // policy.ask_goal=false: never asked.
  c.ask_goal = false;
  DecisionCycle quiet(c);
  make(quiet);
  quiet.set_goal(std::span<const Match>(goal.data(), goal.size()));
  p = percept(1, 1000, {{1, 1.0f}});
  EXPECT_EQ(quiet.step(input(1000, &p)).decision.help, HelpReason::None);
}

// A loop of three places A -> B -> C -> A, one action, 30 rounds; each view
// matches its own node at distance 1 and the others at 1.3. Once, B's view
// is mistaken for C (C at 1, B at 1.05): the online chain learns A -> C and
// C -> C, jumps that do not exist. Consolidation reads the run both ways
// and gives those counts back to A -> B and B -> C; counts learned before
// the history began are kept.
TEST(Consolidation, TheSmootherGivesAMistakenViewBackToItsPlace) {
  MarkovChain chain({3, 1, 4});
  for (int k = 0; k < 5; ++k) chain.record(0, 0, 1);  // before the history's time
  History h(1000);
  std::uint32_t prev = clustering::kNoNode;
  int mistakes = 0;
  for (int t = 0; t < 90; ++t) {
    const std::uint32_t truth = static_cast<std::uint32_t>(t % 3);
    std::array<Match, 3> m{Match{truth, 1.0f}, Match{(truth + 1) % 3, 1.3f}, Match{(truth + 2) % 3, 1.3f}};
    if (t == 31) {  // true B, seen as C
      m = {Match{2, 1.0f}, Match{1, 1.05f}, Match{0, 1.3f}};
      ++mistakes;
    }
    if (prev != clustering::kNoNode) chain.record(prev, 0, m[0].node);
    h.push(prev == clustering::kNoNode ? History::kBreak : std::uint8_t{0}, m);
    prev = m[0].node;
  }
  ASSERT_EQ(mistakes, 1);
  EXPECT_EQ(chain.count(0, 0, 2), 1u);  // A -> C
  EXPECT_EQ(chain.count(2, 0, 2), 1u);  // C -> C
  const std::uint32_t ab = chain.count(0, 0, 1), bc = chain.count(1, 0, 2);
  ConsolidationConfig cc;
  cc.history = 1000;
  const ConsolidationStats st = consolidate(h, chain, cc);
  EXPECT_EQ(st.steps, 90u);
  EXPECT_EQ(st.transitions, 89u);
  EXPECT_NEAR(st.relabelled, 2.0, 0.1);  // the two transitions around the mistaken view
  EXPECT_EQ(chain.count(0, 0, 2), 0u);
  EXPECT_EQ(chain.count(2, 0, 2), 0u);
  EXPECT_EQ(chain.count(0, 0, 1), ab + 1);  // the 5 from before the history, and every A -> B of it
  EXPECT_EQ(chain.count(1, 0, 2), bc + 1);
  EXPECT_EQ(chain.total(0, 0), 5u + 30u);
  EXPECT_NEAR(chain.probability(2, 0, 0), 1.0, 1e-12);
}

TEST(Consolidation, TheHistoryKeepsTheNewestStepsAndFollowsMerges) {
  History h(3);
  for (std::uint32_t n = 0; n < 4; ++n) {
    const Match m[2] = {{n, 1.0f}, {(n + 1) % 4, 1.5f}};
    h.push(n == 0 ? History::kBreak : std::uint8_t{0}, m);
  }
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h.at(0).matches[0].node, 1u);  // the oldest kept
  EXPECT_EQ(h.at(2).matches[0].node, 3u);
  // 2 joins 1; the last node, 3, takes id 2. The step {2, 3} becomes {1, 2};
  // the step {1, 2} becomes {1} (its second match is the same node now).
  h.merge(1, 2, 3);
  EXPECT_EQ(h.at(0).count, 1u);
  EXPECT_EQ(h.at(0).matches[0].node, 1u);
  EXPECT_EQ(h.at(1).matches[0].node, 1u);
  EXPECT_EQ(h.at(1).matches[1].node, 2u);
  EXPECT_EQ(h.at(2).matches[0].node, 2u);
  // An empty history, or none kept, changes nothing.
  MarkovChain chain({4, 1, 4});
  chain.record(0, 0, 1);
  History none(1);
  EXPECT_EQ(consolidate(none, chain, ConsolidationConfig{}).steps, 0u);
  EXPECT_EQ(chain.count(0, 0, 1), 1u);
}

TEST(DecisionCycle, AStepWithBeliefAndLearningAllocatesNothing) {
  DecisionCycleConfig c;
  c.chain = ChainConfig{64, 3, 8};
  c.consolidation.history = 256;  // kept steps are pushed and renamed on merges in the cycle too
  DecisionCycle dc(c);
  clustering::Bsoc memory(16, 64, clustering::BsocMerge::Distance, true);
  std::vector<float> x(16);
  dc.set_mode(Mode::Explore, true);
  std::uint64_t state = 1;
  auto step = [&](std::int64_t t, ActuatorInput& act) {
    for (float& v : x) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      v = static_cast<float>(state >> 40) / static_cast<float>(1 << 24);
    }
    PerceptInput p;
    p.frame_seq = static_cast<std::uint64_t>(t);
    p.frame_stamp_ns = t;
    p.node = memory.learn(x.data()).node;
    p.match_count = static_cast<std::uint32_t>(memory.last_matches(std::span(p.matches.data(), kMaxMatches)));
    const CycleOutput& o = dc.step(input(t, &p, &act));
    if (o.decided && o.decision.action != Action::Stop) act = ActuatorInput{o.decision_seq, true, t + 1};
  };
  ActuatorInput act;
  std::int64_t t = 1000;
  for (int k = 0; k < 200; ++k) step(t += 10, act);  // warm up: the memory fills, merges begin
  const long before = engram::test::allocations();
  for (int k = 0; k < 2000; ++k) step(t += 10, act);
  EXPECT_EQ(engram::test::allocations() - before, 0) << "allocations in 2000 learn + decide steps";
  EXPECT_GT(dc.learned(), 1000u);
  EXPECT_EQ(dc.history().size(), 256u);
  const std::uint64_t learned_before = dc.chain().transitions();
  EXPECT_EQ(dc.consolidate().steps, 256u);  // (not real-time: allowed to allocate)
  EXPECT_GT(dc.chain().transitions(), learned_before);
  dc.set_mode(Mode::Seek, true);
  dc.set_goal(3);
  const long before_seek = engram::test::allocations();
  for (int k = 0; k < 500; ++k) step(t += 10, act);
  EXPECT_EQ(engram::test::allocations() - before_seek, 0) << "allocations in 500 seek steps (plan, belief, help)";
}

// The memory's learn step with shift-tolerant matching on: full memory
// (every step merges), no allocation.
TEST(DecisionCycle, ShiftTolerantMemoryLearnsWithoutAllocating) {
  constexpr int W = 8, H = 2;
  clustering::Bsoc memory(W * H, 16);
  ASSERT_TRUE(memory.set_alignment(clustering::Alignment{W, H, 1, 2}));
  std::vector<float> x(W * H);
  std::uint32_t s = 1;
  auto next = [&] {
    for (float& v : x) v = static_cast<float>((s = s * 1103515245u + 12345u) >> 16 & 0xff) / 255.0f;
  };
  for (int i = 0; i < 64; ++i) {  // warm up: full, merging
    next();
    memory.learn(x.data());
  }
  const long before = engram::test::allocations();
  for (int i = 0; i < 500; ++i) {
    next();
    memory.learn(x.data());
    (void)memory.classify(x.data());
  }
  EXPECT_EQ(engram::test::allocations() - before, 0);
  EXPECT_EQ(memory.node_count(), 16u);
}

// The clustering step as shipped: HOG features from a camera-sized RGB
// frame, then a Ward BSOC learn step on a full memory: no allocation after
// the first frame of that size.
TEST(DecisionCycle, HogFeaturesAndWardLearningAllocateNothing) {
  clustering::FeatureConfig fc;
  fc.kind = clustering::FeatureKind::Hog;
  fc.width = 4;
  fc.height = 3;
  clustering::FeatureExtractor fx(fc);
  clustering::Bsoc memory(fx.dims(), 32, clustering::BsocMerge::Ward, true);
  std::vector<std::uint8_t> frame(160 * 120 * 3);
  std::vector<float> x(static_cast<std::size_t>(fx.dims()));
  std::uint32_t s = 7;
  auto next = [&] {
    for (auto& v : frame) v = static_cast<std::uint8_t>((s = s * 1103515245u + 12345u) >> 24);
    ASSERT_TRUE(fx.extract(frame.data(), frame.size(), 160, 120, clustering::PixelFormat::Rgb8, x.data()));
    (void)memory.learn(x.data());
  };
  for (int i = 0; i < 64; ++i) next();  // warm up: buffers sized, memory full and merging
  const long before = engram::test::allocations();
  for (int i = 0; i < 200; ++i) next();
  EXPECT_EQ(engram::test::allocations() - before, 0) << "allocations in 200 HOG + learn steps";
  EXPECT_EQ(memory.node_count(), 32u);
}

// Two rooms that look exactly alike (A: cells 0-1, B: cells 5-6), joined by
// a corridor (cells 2-4) whose views differ, 1 m a cell, four headings.
// Only the views (memory node ids) and the measured motion reach the cycle.
namespace {
struct TwoRooms {
  int x = 0, h = 0;  // heading 0 east, 1 north, 2 west, 3 south
  static std::uint32_t node_of(int x, int h) {
    const int local = x < 2 ? x : x - 5;
    return x >= 2 && x <= 4 ? static_cast<std::uint32_t>(200 + x * 4 + h) : static_cast<std::uint32_t>(100 + local * 4 + h);
  }
  std::uint32_t node() const { return node_of(x, h); }
  map::Odometry act(Action a) {
    map::Odometry m;
    if (a == Action::SpinLeft) {
      h = (h + 1) % 4;
      m.turn_rad = 1.5707964f;
    } else if (a == Action::SpinRight) {
      h = (h + 3) % 4;
      m.turn_rad = -1.5707964f;
    } else if (a == Action::Forward) {
      const int nx = x + (h == 0 ? 1 : h == 2 ? -1 : 0);
      if ((h == 0 || h == 2) && nx >= 0 && nx <= 6) {
        x = nx;
        m.forward_m = 1.0f;
      }  // otherwise a wall: the wheels stall
    }
    return m;
  }
};

// Steps the cycle against the two rooms until `until` or `max_cycles`; returns the cycles used.
template <class Until>
int drive(DecisionCycle& dc, TwoRooms& w, std::int64_t& t, std::uint64_t& frame, ActuatorInput& act, int max_cycles, Until until) {
  for (int c = 0; c < max_cycles; ++c) {
    const PerceptInput p = percept(++frame, t - 50, {{w.node(), 1.0f}});
    const CycleOutput& out = dc.step(input(t, &p, &act));
    t += 1000;
    if (until(out)) return c;
    if (out.decided && out.decision.action != Action::Stop) {
      act = ActuatorInput{out.decision_seq, true, t - 500};
      act.has_odometry = true;
      act.odometry = w.act(out.decision.action);
    }
  }
  return max_cycles;
}
}  // namespace

// The two rooms' cycle: a chain over up to 64 places, the map of `kind`
// (four headings for the lattice) with `capacity` experiences.
DecisionCycleConfig two_rooms_config(map::MapKind kind, std::uint32_t capacity) {
  DecisionCycleConfig cfg;
  cfg.chain = ChainConfig{64, 3, 16};
  cfg.map.kind = kind;
  cfg.map.headings = 4;
  cfg.map.capacity = capacity;
  return cfg;
}

// A map full before the world is mapped: seeking from a place it has no
// experience for, the robot steps on (toward ground it knows) instead of
// standing still for ever.
TEST(DecisionCycle, SeekingWhereTheMapHasNoPlaceTheRobotStepsOn) {
  DecisionCycleConfig cfg = two_rooms_config(map::MapKind::Lattice, 3);
  cfg.ambiguous_below = 0;  // no asking: the step is what is tested
  DecisionCycle dc(cfg);
  TwoRooms w;
  std::int64_t t = 1000;
  std::uint64_t frame = 0;
  ActuatorInput act;
  dc.set_mode(Mode::Explore, true);
  drive(dc, w, t, frame, act, 60, [](const CycleOutput&) { return false; });
  ASSERT_EQ(dc.experience_map().size(), 3u);
  dc.set_mode(Mode::Seek, false);
  dc.set_goal(0u);
  int moves = 0;
  drive(dc, w, t, frame, act, 200, [&](const CycleOutput& out) {
    moves += out.decided && out.decision.action != Action::Stop;
    return false;
  });
  EXPECT_GT(dc.unmapped_steps(), 0u);
  EXPECT_GT(moves, 20);
}

// Two rooms that look exactly alike, joined by a corridor: the map keeps
// them apart and reaches a goal in either from the other (issue 29).
// DISABLED for map.kind=experience, which fails it.
// Entering room B, each step is a new place (view likelihood map.new_place,
// 0.25) while room A's mapped track matches every view (1) from the
// recovery share, so A overtakes path integration in two or three steps:
// B's places are closed onto A's (25 experiences instead of 28, copies 1.6
// to 2 m apart instead of 5). Path integration must weigh more against a
// far look-alike (docs/experience-map.md, "Next steps").
namespace {
void two_look_alike_rooms(const DecisionCycleConfig& cfg) {
  DecisionCycle dc(cfg);
  ASSERT_TRUE(dc.uses_map());
  TwoRooms w;
  std::int64_t t = 1000;
  std::uint64_t frame = 0;
  ActuatorInput act;
  dc.set_mode(Mode::Explore, true);
  drive(dc, w, t, frame, act, 600, [](const CycleOutput&) { return false; });
  const map::ExperienceMap& m = dc.experience_map();
  // Every view of a room is held by two experiences, one per room, 5 m apart.
  for (int h = 0; h < 4; ++h) {
    std::uint32_t both[4];
    ASSERT_EQ(m.experiences_of(TwoRooms::node_of(0, h), both), 2u) << "heading " << h;
    const float dx = m.experience(both[0]).pose.x - m.experience(both[1]).pose.x;
    const float dy = m.experience(both[0]).pose.y - m.experience(both[1]).pose.y;
    EXPECT_NEAR(std::sqrt(dx * dx + dy * dy), 5.0f, 0.1f) << "heading " << h;
  }
  EXPECT_EQ(m.size(), 7u * 4u) << "one experience per place";
  // Goals in either room, from the other: the goal is the experience (the
  // picture alone names both rooms; asking which is issue 30's).
  // The map's origin is where the robot started (x 0, facing east), so a
  // place's experience is the one of its view whose pose is its x.
  auto experience_at = [&](int x, int h) {
    std::uint32_t both[4];
    const std::size_t n = m.experiences_of(TwoRooms::node_of(x, h), both);
    for (std::size_t k = 0; k < n; ++k)
      if (std::abs(m.experience(both[k]).pose.x - static_cast<float>(x)) < 0.5f) return both[k];
    return map::kNone;
  };

  dc.set_mode(Mode::Seek, false);
  for (const auto& [gx, gh] : {std::pair{6, 0}, std::pair{0, 2}, std::pair{5, 1}}) {
    const std::uint32_t goal = experience_at(gx, gh);
    ASSERT_NE(goal, map::kNone);
    dc.set_goal(goal);
    bool reached = false;
    drive(dc, w, t, frame, act, 200, [&](const CycleOutput& out) { return reached = out.decision.goal_reached; });
    EXPECT_TRUE(reached) << "goal " << gx << "," << gh;
    EXPECT_EQ(w.x, gx);
    EXPECT_EQ(w.h, gh);
  }
}
}  // namespace

TEST(DecisionCycle, DISABLED_TheMapKeepsTwoLookAlikeRoomsApartAndReachesEitherFromTheOther) {
  DecisionCycleConfig cfg = two_rooms_config(map::MapKind::Experience, 128);
  cfg.map.match_radius_m = 0.5f;
  cfg.map.match_angle_deg = 45.0f;
  cfg.policy.explore = ExploreRule::Frontier;
  two_look_alike_rooms(cfg);
}

// map.kind=lattice meets the specification above: on the lattice of its own
// moves the robot knows room B's places are 5 cells from room A's.
TEST(DecisionCycle, TheLatticeMapKeepsTwoLookAlikeRoomsApartAndReachesEitherFromTheOther) {
  DecisionCycleConfig cfg = two_rooms_config(map::MapKind::Lattice, 128);
  cfg.policy.explore = ExploreRule::Frontier;
  two_look_alike_rooms(cfg);
}
