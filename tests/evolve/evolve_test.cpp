// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/problems/rosenbrock.hpp>

#include "error_text.hpp"
#include "evolve/batch_de.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "two_part_run.hpp"

namespace hormodular {
namespace {

using hormodular::testing::errorOf;
using hormodular::testing::expectSameRun;
using hormodular::testing::runInTwoParts;

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hormodular-evolve-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(BatchDe, BitIdenticalToPagmoDeVariant7) {
  const pagmo::problem problem{pagmo::rosenbrock(6)};
  for (unsigned workers : {1u, 2u}) {
    const pagmo::population start(problem, 20, 42);
    pagmo::algorithm reference(pagmo::de(25, 1.0, 0.9, 7, 0, 0, 7));
    const auto expected = reference.evolve(start);

    BatchDe ours(1, 1.0, 0.9, 7);
    ours.set_bfe(pagmo::bfe(ThreadEvaluator{workers}));
    pagmo::algorithm algorithm(ours);
    auto population = start;
    for (int g = 0; g < 25; ++g) population = algorithm.evolve(population);  // one generation at a time
    EXPECT_EQ(population.get_x(), expected.get_x()) << workers << " workers";
    EXPECT_EQ(population.get_f(), expected.get_f());
    EXPECT_EQ(population.champion_x(), expected.champion_x());
  }
}

TEST(Bounds, ParseAndValidate) {
  const auto b = GenotypeBounds::parse("A=0:80,O=-45:45");
  EXPECT_EQ(b.amplitudeMax, 80);
  EXPECT_EQ(b.offsetMin, -45);
  EXPECT_EQ(b.frequencyMax, 1.5);
  EXPECT_EQ(GenotypeBounds::parse(b.toString()), b);
  EXPECT_THROW(GenotypeBounds::parse("A=60:10"), Error);
  EXPECT_THROW(GenotypeBounds::parse("A=0:100"), Error);
  EXPECT_THROW(GenotypeBounds::parse("Q=0:1"), Error);
  // A gene given twice, or an empty entry, is never silently the last range or nothing.
  EXPECT_NE(errorOf([] { GenotypeBounds::parse("A=0:60,a=0:30"); }).find("bounds: A is given twice"),
            std::string::npos);
  EXPECT_NE(errorOf([] { GenotypeBounds::parse("A=0:60,"); }).find("bounds: an empty entry"), std::string::npos);
  EXPECT_NE(errorOf([] { GenotypeBounds::parse("A=0:60,,O=0:1"); }).find("bounds: an empty entry"), std::string::npos);
  EXPECT_THROW(GenotypeBounds::parse("A=x:1"), Error);
  // A gait model's own genes: named by the model, within the column's documented range.
  const auto k = GenotypeBounds::parse("K=2:12");
  EXPECT_EQ(GenotypeBounds::parse(k.toString()), k);
  EXPECT_NO_THROW(k.checkFits(*gaitModels().get("cpg")));
  EXPECT_EQ(k.rangeOf(gaitModels().get("cpg")->extraColumns().at(0)), std::make_pair(2.0, 12.0));
  EXPECT_THROW(k.checkFits(*gaitModels().get("sinusoid")), Error);
  EXPECT_THROW(GenotypeBounds::parse("K=0:30").checkFits(*gaitModels().get("cpg")), Error);
  EXPECT_THROW(GenotypeBounds::parse("K=-1:3").checkFits(*gaitModels().get("cpg")), Error);
  EXPECT_THROW(GenotypeBounds::parse("K=5:3"), Error);
}

TEST(Genotype, ACpgGenotypeHasTheCouplingAfterEachPhi) {
  const Genotype g = decodeGenotype({10, 5, 20, 7, 30, -2, 40, 12, 0.5}, 1);
  ASSERT_EQ(g.modules.size(), 2u);
  EXPECT_EQ(g.modules[1].extra, std::vector<double>{12});
  EXPECT_EQ(encodeGenotype(g), (pagmo::vector_double{10, 5, 20, 7, 30, -2, 40, 12, 0.5}));
  EXPECT_EQ(genotypeDimension(2, 1), 9u);
  const auto cpg = gaitModels().get("cpg");
  const Genotype parsed = parseGenotype(formatGenotype(g), "g", 2, nullptr, true, std::nullopt, *cpg);
  EXPECT_EQ(parsed, g);
  EXPECT_THROW(parseGenotype(formatGenotype(g), "g", 2, nullptr), Error);  // rows of 4 are not a sinusoid's
  EXPECT_THROW(parseGenotype("10 5 20 25\n1\n", "g", 1, nullptr, true, std::nullopt, *cpg), Error);  // K > 20
}

TEST(Genotype, OutOfRangeCandidatesAreRepaired) {
  const Genotype g = decodeGenotype({80, -30, 10, 1.2});
  EXPECT_EQ(g.modules[0].amplitude, 60);  // 90 - |O|
  EXPECT_EQ(g.frequency, 1.2);
  EXPECT_EQ(encodeGenotype(decodeGenotype({10, 5, 20, 30, -2, 40, 0.5})),
            (pagmo::vector_double{10, 5, 20, 30, -2, 40, 0.5}));
  GenotypeBounds b;
  const Genotype n = denormalizeGenotype(Genotype{{{-1, 0, 1}}, 1}, b);
  EXPECT_EQ(n.modules[0], (OscillatorParams{0, 0, 360}));
  EXPECT_EQ(n.frequency, 1.5);
  EXPECT_EQ(errorOf([&] {
              denormalizeGenotype(Genotype{{{0, 0, 0}, {0, 2, 0}}, 0}, b, "v.txt");
            }),
            "v.txt: module 1 O: normalised 2 is outside [-1, 1]");
}

EvolutionConfig small() {
  EvolutionConfig c;
  c.population = 8;
  c.generations = 3;
  c.evaluationTime = 2;
  c.seed = 5;
  c.protocol = Protocol::thesis();
  return c;
}

TEST(Evolution, ImprovesOnGenerationZeroAndIsReproducibleWhateverTheWorkers) {
  const auto a = scratch("a"), b = scratch("b");
  auto runA =
      EvolutionRun::create(a, kSource / "robots/multidof-7-tripod.xml", small(), false, pagmo::bfe(ThreadEvaluator{1}));
  runA.run();
  auto runB =
      EvolutionRun::create(b, kSource / "robots/multidof-7-tripod.xml", small(), false, pagmo::bfe(ThreadEvaluator{2}));
  runB.run();
  ASSERT_EQ(runA.log().size(), 4u);
  EXPECT_GT(runA.log().back().best, runA.log().front().best);
  EXPECT_EQ(runA.best(), runB.best());
  for (size_t g = 0; g < runA.log().size(); ++g) {
    EXPECT_EQ(runA.log()[g].best, runB.log()[g].best);
    EXPECT_EQ(runA.log()[g].mean, runB.log()[g].mean);
    EXPECT_EQ(runA.log()[g].evaluations, runB.log()[g].evaluations);
  }
  EXPECT_EQ(runA.log().back().evaluations, 8u * 4u);
  // The run folder has everything a user needs.
  for (const char* f : {"robot.xml", "settings.json", "run.json", "log.csv", "best.genotype", "T1.txt",
                        "frequencies.txt", "summary.json", "checkpoint.bin"})
    EXPECT_TRUE(std::filesystem::exists(a / f)) << f;
  EXPECT_EQ(readGenotype(a / "best.genotype", 7, nullptr), runA.best());
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

// A batch of several robots (Python's evaluate(pairs=…)): each candidate scores what its robot's
// problem scores it, open loop or keyed for the hormone controller, whatever the workers.
TEST(Evaluators, CandidatesOfSeveralRobotsScoreWhatTheirProblemsScore) {
  EvaluationSetup cpg;
  cpg.gaitModel = "cpg";
  const auto problemOf = [](const char* robot, const EvaluationSetup& evaluation) {
    const auto file = kSource / "robots" / robot;
    return GaitProblem(readTextFile(file), file.string(), SimulationSettings{}, GenotypeBounds{}, 1.5, Protocol::tree(),
                       evaluation);
  };
  const GaitProblem tripod = problemOf("multidof-7-tripod.xml", cpg), walker = problemOf("walker-6.xml", {});
  const auto middle = [](const GaitProblem& p, double at) {
    const auto [low, high] = p.get_bounds();
    pagmo::vector_double x(low.size());
    for (size_t i = 0; i < x.size(); ++i) x[i] = low[i] + at * (high[i] - low[i]);
    return x;
  };
  const auto poolOf = [](const GaitProblem& p) {
    return std::make_shared<SimulationPool>(MujocoModel::build(p.robot(), p.settings()));
  };
  const auto tripodPool = poolOf(tripod), walkerPool = poolOf(walker);
  std::vector<GaitCandidate> batch;
  std::vector<double> expected;
  for (double at : {0.3, 0.7}) {
    const auto x = middle(tripod, at);
    batch.push_back(
        keyedCandidate(tripodPool, tripod.robot(), tripod.moduleGenotype(x), tripod.gaitModel(), Protocol::tree()));
    expected.push_back(tripod.speed(x));
    const auto y = middle(walker, at);
    batch.push_back({walkerPool, walker.moduleGenotype(y), std::nullopt, walker.robot()});
    expected.push_back(walker.speed(y));
  }
  for (unsigned workers : {1u, 2u, 3u}) EXPECT_EQ(evaluateCandidates(batch, 1.5, workers), expected) << workers;
  EXPECT_NE(expected[0], expected[2]);
  EXPECT_NE(expected[1], expected[3]);
  // The thesis protocol cannot key Walker-6.
  EXPECT_THROW(keyedCandidate(walkerPool, walker.robot(), batch[1].genotype, tripod.gaitModel(), Protocol::thesis()),
               Error);
}

// Evolved in the tree protocol's key space, the run folder is a tree gait folder, and what the
// hormone controller runs from it is exactly the best individual, module by module.
TEST(Evolution, TreeProtocolRunsGiveTheGaitTheHormoneControllerRuns) {
  const auto folder = scratch("tree");
  EvolutionConfig c = small();
  c.protocol = Protocol::tree();
  c.generations = 1;
  auto run = EvolutionRun::create(folder, kSource / "robots/walker-6.xml", c, false, pagmo::bfe(ThreadEvaluator{2}));
  run.run();
  EXPECT_EQ(run.problem().parameterSets(), 6);
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(folder, {}, nullptr));
  EXPECT_EQ(gaits->protocol, Protocol::tree());
  const auto outcome = runProtocolDry(run.problem().robot(), {Protocol::tree(), gaits});
  const Genotype best = run.best();
  for (size_t i = 0; i < best.modules.size(); ++i) EXPECT_EQ(outcome.modules[i].parameters, best.modules[i]) << i;
  EXPECT_EQ(gaits->frequencies.find(*outcome.configuration), best.frequency);
  EXPECT_EQ(readGenotype(folder / "best.genotype", 6, nullptr), best);
  // The thesis protocol cannot name Walker-6, so it has no keys to evolve for.
  c.protocol = Protocol::thesis();
  try {
    EvolutionRun::create(scratch("thesis"), kSource / "robots/walker-6.xml", c, false, pagmo::bfe(ThreadEvaluator{1}));
    ADD_FAILURE() << "evolved for keys the protocol does not give";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the thesis protocol does not recognise this robot"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(folder);
  std::filesystem::remove_all(scratch("thesis"));
}

TEST(Evolution, ResumesBitIdentically) {
  const auto whole = scratch("whole"), parts = scratch("parts");
  const auto robot = kSource / "robots/multidof-9-quad.xml";
  auto reference = EvolutionRun::create(whole, robot, small(), false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  expectSameRun(runInTwoParts(parts, robot, small()), reference, "de");
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(parts);
}

// A cpg run evaluated with the hormone controller on drifting, lossy clocks resumes bit for bit, and
// its folder records the model: the hormone controller runs it as the cpg it was evolved as.
TEST(Evolution, ACpgRunOnDriftingClocksResumesBitIdentically) {
  const auto whole = scratch("cpg-whole"), parts = scratch("cpg-parts");
  const auto robot = kSource / "robots/kusanagi-2.xml";
  EvolutionConfig c = small();
  c.protocol = Protocol::tree();
  c.evaluation.gaitModel = "cpg";
  c.evaluation.transport.driftPpm = 5000;
  c.evaluation.transport.randomPhase = true;
  c.evaluation.transport.loss = 0.1;
  auto reference = EvolutionRun::create(whole, robot, c, false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  expectSameRun(runInTwoParts(parts, robot, c), reference, "cpg");
  EXPECT_EQ(gaitFolderModel(whole), "cpg");
  const GaitLibrary gaits = readGaitLibrary(whole, {}, nullptr);
  EXPECT_EQ(gaits.gaitModel, "cpg");
  for (const auto& [key, p] : gaits.tables.begin()->second.rows()) {
    ASSERT_EQ(p.extra.size(), 1u);
    EXPECT_GE(p.extra[0], 0);
    EXPECT_LE(p.extra[0], 20);
  }
  // The same genes evaluated open loop (no coupling, exact clocks) give another speed.
  EvolutionConfig open = c;
  open.evaluation = {};
  open.evaluation.gaitModel = "cpg";
  auto other = EvolutionRun::create(scratch("cpg-ideal"), robot, open, false, pagmo::bfe(ThreadEvaluator{1}));
  other.run();
  EXPECT_NE(other.log().front().best, reference.log().front().best);
  for (const auto& dir : {whole, parts, scratch("cpg-ideal")}) std::filesystem::remove_all(dir);
}

// A run evolved for several grounds: each candidate walks on every one, its fitness is their mean
// (or the least), the grounds are in run.json and the checkpoint, and it resumes bit for bit.
TEST(Evolution, ARunOnATerrainSetScoresEveryGroundAndResumesBitIdentically) {
  const auto whole = scratch("terrain-whole"), parts = scratch("terrain-parts");
  const auto robot = kSource / "robots/multidof-7-tripod.xml";
  EvolutionConfig c = small();
  c.evaluation.terrains = {parseTerrain("flat"), parseTerrain("rough:0.02:0.25:3"), parseTerrain("slope:10")};
  auto reference = EvolutionRun::create(whole, robot, c, false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  expectSameRun(runInTwoParts(parts, robot, c), reference, "terrains");
  const std::string run = readTextFile(whole / "run.json");
  EXPECT_NE(run.find("\"rough:0.02:0.25:3\""), std::string::npos) << run;
  EXPECT_NE(run.find("\"aggregate\": \"mean\""), std::string::npos) << run;

  const std::string xml = readTextFile(robot);
  const GaitProblem set(xml, robot.string(), {}, {}, 2.0, Protocol::tree(), c.evaluation);
  const pagmo::vector_double x = set.get_bounds().second;
  double total = 0, least = 1e300;
  for (const Terrain& t : c.evaluation.terrains) {
    SimulationSettings s;
    s.terrain = t;
    const double v = GaitProblem(xml, robot.string(), s, {}, 2.0, Protocol::tree()).speed(x);
    total += v;
    least = std::min(least, v);
  }
  EXPECT_DOUBLE_EQ(set.speed(x), total / 3);
  EvaluationSetup worst = c.evaluation;
  worst.aggregateMin = true;
  EXPECT_DOUBLE_EQ(GaitProblem(xml, robot.string(), {}, {}, 2.0, Protocol::tree(), worst).speed(x), least);
  EXPECT_NE(total / 3, least);
  for (const auto& dir : {whole, parts}) std::filesystem::remove_all(dir);
}

// The module a run was built of comes back with it: from settings.json and from the checkpoint.
TEST(Evolution, ARunOfSmallModulesResumesWithThem) {
  const auto whole = scratch("sg90-whole"), parts = scratch("sg90-parts");
  const auto robot = kSource / "robots/kusanagi-2.xml";
  EvolutionConfig c = small();
  c.protocol = Protocol::tree();
  c.settings = withModule(c.settings, "towerpro-sg90");
  auto reference = EvolutionRun::create(whole, robot, c, false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  const EvolutionRun resumed = runInTwoParts(parts, robot, c);
  EXPECT_EQ(resumed.problem().settings().module.name, "towerpro-sg90");
  EXPECT_EQ(resumed.problem().settings(), c.settings);
  expectSameRun(resumed, reference, "towerpro-sg90");
  // The same run on the default module evolves other gaits.
  EvolutionConfig thesis = c;
  thesis.settings = SimulationSettings{};
  auto other = EvolutionRun::create(scratch("sg90-thesis"), robot, thesis, false, pagmo::bfe(ThreadEvaluator{1}));
  other.run();
  EXPECT_NE(other.log().back().best, reference.log().back().best);
  for (const auto& dir : {whole, parts, scratch("sg90-thesis")}) std::filesystem::remove_all(dir);
}

TEST(Evolution, OtherAlgorithmsRunAndResume) {
  const auto robot = kSource / "robots/multidof-7-tripod.xml";
  for (const char* algorithm : {"sade", "cmaes", "pso_gen", "bee_colony"}) {
    const auto whole = scratch(std::string(algorithm) + "-whole"), parts = scratch(std::string(algorithm) + "-parts");
    EvolutionConfig c = small();
    c.algorithm = algorithm;
    c.evaluationTime = 1;
    c.generations = 2;
    auto reference = EvolutionRun::create(whole, robot, c, false, pagmo::bfe(ThreadEvaluator{2}));
    reference.run();
    EXPECT_GE(reference.log().back().best, reference.log().front().best) << algorithm;
    const EvolutionRun resumed = runInTwoParts(parts, robot, c);
    if (std::string(algorithm) == "pso_gen") {
      // pagmo does not serialise pso_gen's particle velocities and memory: the resumed generation
      // runs from the checkpointed population but cannot be the uninterrupted one.
      ASSERT_EQ(resumed.log().size(), reference.log().size());
      EXPECT_EQ(resumed.log().back().evaluations, reference.log().back().evaluations);
      EXPECT_EQ(resumed.log()[1].best, reference.log()[1].best);  // the part before the checkpoint
    } else {
      expectSameRun(resumed, reference, algorithm);
    }
    std::filesystem::remove_all(whole);
    std::filesystem::remove_all(parts);
  }
}

// Regression: pagmo's cmaes state can hold NaN (and stale memory) that a text archive wrote but
// could not read back ("input stream error" on resume, depending on what the heap held). The
// read-back state must be the written one: the resumed run is the uninterrupted one.
TEST(Evolution, CmaesCheckpointsAlwaysReadBack) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const auto whole = scratch("cmaes-whole-" + std::to_string(seed)),
               parts = scratch("cmaes-parts-" + std::to_string(seed));
    const auto robot = kSource / "robots/multidof-9-quad.xml";
    EvolutionConfig c = small();
    c.algorithm = "cmaes";
    c.evaluationTime = 0.5;
    c.generations = 2;
    c.seed = seed;
    auto reference = EvolutionRun::create(whole, robot, c, false, pagmo::bfe(ThreadEvaluator{1}));
    reference.run();
    expectSameRun(runInTwoParts(parts, robot, c), reference, "seed " + std::to_string(seed));
    std::filesystem::remove_all(whole);
    std::filesystem::remove_all(parts);
  }
}

// Killed while its first population was evaluated, a run has run.json, robot.xml and settings.json
// and no checkpoint: --resume starts it from its seed and it ends as the uninterrupted run, bit for
// bit (it was refused before: "start again with --force").
TEST(Evolution, ARunStoppedBeforeItsFirstCheckpointResumesFromItsSeed) {
  const auto robot = kSource / "robots/multidof-7-tripod.xml";
  EvolutionConfig c = small();
  c.generations = 2;
  const auto whole = scratch("whole");
  auto reference = EvolutionRun::create(whole, robot, c, false, pagmo::bfe(ThreadEvaluator{2}));
  reference.run();
  const auto cut = scratch("cut");
  EvolutionRun::create(cut, robot, c, false, pagmo::bfe(ThreadEvaluator{1})).run();
  for (const auto& entry : std::filesystem::directory_iterator(cut)) {
    const std::string name = entry.path().filename().string();
    if (name != "run.json" && name != "robot.xml" && name != "settings.json") std::filesystem::remove(entry.path());
  }
  auto resumed = EvolutionRun::resume(cut, pagmo::bfe(ThreadEvaluator{1}));
  EXPECT_EQ(resumed.generation(), 0u);
  EXPECT_TRUE(std::filesystem::exists(cut / "checkpoint.bin"));
  resumed.run();
  expectSameRun(resumed, reference, "resumed without a checkpoint");
  EXPECT_EQ(readTextFile(cut / "T1.txt"), readTextFile(whole / "T1.txt"));
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(cut);
}

TEST(Evolution, BadInputIsRefusedAndNothingIsOverwritten) {
  const auto robot = kSource / "robots/multidof-7-tripod.xml";
  const pagmo::bfe one(ThreadEvaluator{1});
  EvolutionConfig c = small();
  c.algorithm = "simplex";
  EXPECT_NE(errorOf([&] {
              EvolutionRun::create(scratch("x"), robot, c, false, one);
            }).find("\"simplex\" is not an evolution algorithm (known: bee_colony, cmaes, de"),
            std::string::npos);
  c = small();
  c.algorithm = "sade";
  c.population = 5;
  EXPECT_NE(errorOf([&] { EvolutionRun::create(scratch("x"), robot, c, false, one); }).find("too small for sade"),
            std::string::npos);

  const auto dir = scratch("existing");
  c = small();
  c.generations = 1;
  EvolutionRun::create(dir, robot, c, false, one).run();
  const std::string log = readTextFile(dir / "log.csv");
  EXPECT_NE(errorOf([&] { EvolutionRun::create(dir, robot, c, false, one); }).find("already holds an evolution run"),
            std::string::npos);
  EXPECT_EQ(readTextFile(dir / "log.csv"), log);
  EXPECT_NE(errorOf([&] {
              EvolutionRun::resume(dir, one, kSource / "robots/multidof-9-quad.xml");
            }).find("was made for another robot (MultiDof-7-tripod)"),
            std::string::npos);

  // A torn checkpoint (cut short) and a corrupt one (a flipped byte) are refused.
  const std::string checkpoint = readFileBytes(dir / "checkpoint.bin");
  writeFileAtomically(dir / "checkpoint.bin", checkpoint.substr(0, checkpoint.size() / 2));
  EXPECT_NE(errorOf([&] { EvolutionRun::resume(dir, one); }).find("torn or corrupt"), std::string::npos);
  std::string flipped = checkpoint;
  flipped[flipped.size() - 10] ^= 1;
  writeFileAtomically(dir / "checkpoint.bin", flipped);
  EXPECT_NE(errorOf([&] { EvolutionRun::resume(dir, one); }).find("torn or corrupt"), std::string::npos);
  writeFileAtomically(dir / "checkpoint.bin", checkpoint);
  EXPECT_NO_THROW(EvolutionRun::resume(dir, one));
  // --force starts over.
  EXPECT_NO_THROW(EvolutionRun::create(dir, robot, c, true, one));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hormodular
