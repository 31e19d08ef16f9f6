#include "avsa/attention/attention.hpp"
#include "avsa/attention/vision_events.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"

namespace avsa::attention {
namespace {

namespace fs = std::filesystem;

KnowledgeBase paperKnowledge() {
  // Sect. 8.1: a triangle and a rectangle, 525 and 262 Hz, associated as flute and violin.
  const fs::path p = fs::temp_directory_path() / "avsa_kb_paper.yaml";
  std::ofstream(p) << R"(sounds:
  - {name: high, f0_hz: 525, harmonics: [1, 2, 3, 4, 5]}
  - {name: low, f0_hz: 262, harmonics: [1, 2, 3, 4, 5, 6, 7, 8]}
shapes:
  - {name: triangle, vertices: [[0, 0], [10, 0], [5, 8.66]], edges: [[0, 1], [1, 2], [2, 0]]}
  - {name: rectangle, vertices: [[0, 0], [14, 0], [14, 14], [0, 14]], edges: [[0, 1], [1, 2], [2, 3], [3, 0]]}
objects:
  - {name: flute, shape: triangle, sound: high}
  - {name: violin, shape: rectangle, sound: low}
)";
  return KnowledgeBase::load(p);
}

/// A visual observation of a polygon at a report-frame position (cm), seen in the image at
/// pixel offset `at`.
VisualObservation seen(double t, const std::vector<cv::Point2d>& shape, cv::Point2d at,
                       Eigen::Vector3d report_cm) {
  VisualObservation v;
  v.t = t;
  for (const auto& p : shape) v.corners_left.push_back(at + 4.0 * p);
  v.corners_right = v.corners_left;
  const robot::ReportFrame frame(Eigen::Vector3d(0.1, 0, 1.2));
  v.center_world = frame.toWorldFromCm(report_cm);
  v.direction = robot::attentionAngles(report_cm);
  return v;
}

const std::vector<cv::Point2d> kSquare = {{0, 0}, {14, 0}, {14, 14}, {0, 14}};
const std::vector<cv::Point2d> kTriangle = {{0, 0}, {10, 0}, {5, 8.66}};

AuditoryObservation heard(double t, double f0, double az, bool onset = true) {
  return {t, onset, f0, {1, 2, 3}, az, 0.9};
}

/// A sighting with a stereo covariance of sigma_m per axis.
VisualObservation seenWithin(double t, const std::vector<cv::Point2d>& shape, cv::Point2d at,
                             Eigen::Vector3d report_cm, double sigma_m) {
  VisualObservation v = seen(t, shape, at, std::move(report_cm));
  v.center_covariance = sigma_m * sigma_m * Eigen::Matrix3d::Identity();
  return v;
}

bool has(const Decision& d, Stimulus::Kind kind, const std::string& object) {
  return std::any_of(d.stimuli.begin(), d.stimuli.end(),
                     [&](const Stimulus& s) { return s.kind == kind && s.object == object; });
}

TEST(SelectiveAttention, FollowsTheFluteViolinNarrativeOfFig10) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  std::vector<std::string> focus;
  // t = 0: the violin visible on the right: new, strong.
  focus.push_back(
      *att.process(0.0, {seen(0.0, kSquare, {400, 300}, {27, -38, 183})}, {}, "vision").focus);
  // t = 1: the robot has turned to it; the violin plays.
  focus.push_back(*att.process(2.0, {seen(2.0, kSquare, {320, 240}, {27, -38, 183})},
                               {heard(2.0, 262, 9)}, "audio+vision")
                       .focus);
  // t = 2: the violin has moved 50 cm left (the last event of the move).
  focus.push_back(*att.process(4.0, {seen(4.0, kSquare, {330, 240}, {-23, -38, 183})},
                               {heard(4.0, 262, -7, false)}, "vision")
                       .focus);
  // t = 3: the invisible flute plays (new: strong); after turning, it is seen.
  focus.push_back(*att.process(6.0, {}, {heard(6.0, 525, -35)}, "audio").focus);
  att.process(7.0, {seen(7.0, kTriangle, {320, 240}, {-123, -39, 183})}, {}, "vision");
  // t = 4: the flute stops; the violin moves 30 cm left into view: a motion (0.6) against the
  // flute's exp(-2.5 (1/30 + 1/10)) = 0.72.
  const auto d4 = att.process(8.5, {seenWithin(8.5, kSquare, {420, 260}, {-53, -38, 183}, 0.005)},
                              {heard(8.5, 525, -33, false)}, "vision");
  EXPECT_TRUE(has(d4, Stimulus::Kind::kMoved, "violin"));
  focus.push_back(*d4.focus);
  // Between events nothing moves the focus, although by 10.9 s the violin's 0.6 exp(-2.4/30)
  // = 0.554 exceeds the flute's exp(-4.9 (1/30 + 1/10)) = 0.520 by more than the margin.
  const auto d45 = att.process(10.9, {}, {}, "update");
  EXPECT_GT(d45.log["attention"]["violin"].get<double>(),
            d45.log["attention"]["flute"].get<double>() + 0.02);
  EXPECT_EQ(*d45.focus, "flute");
  // t = 5: the violin moves the last 10 cm: the motion wins over the habituated flute (0.52).
  const auto d5 = att.process(11.0, {seenWithin(11.0, kSquare, {440, 260}, {-63, -38, 183}, 0.005)},
                              {}, "vision");
  focus.push_back(*d5.focus);
  ASSERT_TRUE(d5.focus_cause.has_value());
  EXPECT_EQ(d5.focus_cause->kind, Stimulus::Kind::kMoved);
  // t = 6: the flute plays again: its onset (0.6) against the violin's 0.6 exp(-2 (1/30 + 1/10)).
  focus.push_back(*att.process(13.0, {}, {heard(13.0, 525, -36)}, "audio").focus);
  EXPECT_THAT(focus, ::testing::ElementsAre("violin", "violin", "violin", "flute", "flute",
                                            "violin", "flute"));
  EXPECT_EQ(att.map().objects.size(), 2u);
}

TEST(SelectiveAttention, HabituationOutlastsTheFocusAndSlowMotionStillDrawsAttention) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  // The violin is seen and attended for 8 s: exp(-8/30) exp(-8/10) = 0.34 left.
  att.process(0.0, {seenWithin(0.0, kSquare, {400, 300}, {27, -38, 183}, 0.005)}, {}, "vision");
  // The flute sounds: new, strong, it takes the focus.
  EXPECT_EQ(*att.process(8.0, {}, {heard(8.0, 525, -35)}, "audio").focus, "flute");
  const double violin_at_8 = att.attentionValue(*att.map().find("violin"), 8.0);
  EXPECT_NEAR(violin_at_8, std::exp(-8.0 / 30) * std::exp(-8.0 / 10), 1e-9);
  // Out of the focus the violin keeps its habituation: its value only fades on.
  const double violin_at_9 = att.attentionValue(*att.map().find("violin"), 9.0);
  EXPECT_NEAR(violin_at_9, violin_at_8 * std::exp(-1.0 / 30), 1e-9);
  // Seen again in place (the robot turned: other pixels): at rest, nothing drawn.
  const auto rest =
      att.process(9.0, {seenWithin(9.0, kSquare, {380, 300}, {27, -38, 183}, 0.005)}, {}, "vision");
  EXPECT_TRUE(rest.stimuli.empty());
  EXPECT_NEAR(att.attentionValue(*att.map().find("violin"), 9.0), violin_at_9, 1e-9);
  // 1 cm per sighting with 5 mm per axis: each step alone is d^2 / (2 sigma^2) = 2 (far below
  // the gate of 16.27), but from where the violin was at rest it passes the gate at 3 cm
  // (18 > 16.27): a moving object (medium, dishabituated: 0.6).
  for (int k = 1; k <= 3; ++k) {
    const double t = 9.0 + 0.1 * k;
    const auto d = att.process(
        t, {seenWithin(t, kSquare, {400.0 - 3 * k, 300}, {27.0 - 1.0 * k, -38, 183}, 0.005)}, {},
        "vision");
    EXPECT_EQ(has(d, Stimulus::Kind::kMoved, "violin"), k == 3) << k;
  }
  EXPECT_NEAR(att.attentionValue(*att.map().find("violin"), 9.3), 0.6, 1e-9);
}

TEST(SelectiveAttention, DecayBetweenEventsNeverMovesTheFocus) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  att.process(0.0, {seenWithin(0.0, kSquare, {400, 300}, {27, -38, 183}, 0.005)}, {}, "vision");
  // The flute sounds at 1 s: new, strong, the focus; it habituates, the violin only fades:
  // the violin's exp(-t/30) exp(-1/10) passes the flute's exp(-(t-1)(1/30 + 1/10)) + 0.02 at
  // about 1.9 s.
  EXPECT_EQ(*att.process(1.0, {}, {heard(1.0, 525, -35)}, "audio").focus, "flute");
  bool crossed = false;
  for (int k = 1; k <= 300; ++k) {  // 30 s of rounds without a stimulus, some with sightings
    const double t = 1.0 + 0.1 * k;
    const std::vector<VisualObservation> v =
        k % 2 == 0 ? std::vector<VisualObservation>{seenWithin(t, kSquare, {400, 300},
                                                               {27, -38, 183}, 0.005)}
                   : std::vector<VisualObservation>{};
    const auto d = att.process(t, v, {}, k % 2 == 0 ? "vision: frame" : "update");
    EXPECT_TRUE(d.stimuli.empty()) << t;
    EXPECT_EQ(*d.focus, "flute") << t;
    EXPECT_FALSE(d.focus_cause.has_value());
    EXPECT_FALSE(d.log.contains("focus_change"));
    crossed = crossed || d.log["attention"]["violin"].get<double>() >
                             d.log["attention"]["flute"].get<double>() + 0.02;
  }
  EXPECT_TRUE(crossed);  // the values did cross: only the rule kept the focus
  // An offset is an event but raises nothing: the focus stays.
  EXPECT_EQ(*att.process(31.5, {}, {heard(31.5, 525, -35, false)}, "audio").focus, "flute");
  // The next stimulus re-evaluates: the violin moves.
  const auto d = att.process(32.0, {seenWithin(32.0, kSquare, {380, 300}, {17, -38, 183}, 0.005)},
                             {}, "vision");
  EXPECT_EQ(*d.focus, "violin");
  ASSERT_TRUE(d.focus_cause.has_value());
  EXPECT_EQ(d.focus_cause->kind, Stimulus::Kind::kMoved);
  EXPECT_EQ(d.log["focus_change"]["from"], "flute");
  EXPECT_EQ(d.log["focus_change"]["cause"]["kind"], "moved");
  EXPECT_EQ(d.log["focus_change"]["cause"]["object"], "violin");
}

TEST(SelectiveAttention, AStimulusNeverLowersTheAttentionOfItsObject) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  // A new object that keeps moving: every sighting 5 cm on (sigma 5 mm: each is a motion).
  double before = 1.0;
  for (int k = 0; k < 10; ++k) {
    const double t = 0.2 * k;
    const auto d = att.process(
        t, {seenWithin(t, kSquare, {400.0 - 10 * k, 300}, {27.0 - 5 * k, -38, 183}, 0.005)}, {},
        "vision");
    const double after = att.attentionValue(*att.map().find("violin"), t);
    if (k > 0) {
      EXPECT_TRUE(has(d, Stimulus::Kind::kMoved, "violin")) << k;
      EXPECT_GE(after, before - 1e-12) << k;
    }
    before = att.attentionValue(*att.map().find("violin"), t + 0.2);
  }
  // A sound that starts shortly after a new object appeared keeps its high value: the onsets
  // of the violin (each after more than reonset_s of silence) never bring it down to medium.
  att.process(2.0, {}, {heard(2.0, 262, -18)}, "audio");
  for (int k = 1; k <= 5; ++k) {
    const double t_off = 2.0 + 1.5 * k - 0.9;
    att.process(t_off, {}, {heard(t_off, 262, -18, false)}, "audio");
    const double t = 2.0 + 1.5 * k;
    const double value_before = att.attentionValue(*att.map().find("violin"), t);
    const auto d = att.process(t, {}, {heard(t, 262, -18)}, "audio");
    EXPECT_TRUE(has(d, Stimulus::Kind::kOnset, "violin")) << k;
    EXPECT_GE(att.attentionValue(*att.map().find("violin"), t), value_before - 1e-12) << k;
    EXPECT_GE(att.attentionValue(*att.map().find("violin"), t), 0.6 - 1e-12) << k;
  }
}

TEST(SelectiveAttention, ASoundBackAfterAShortGapIsOneSound) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  att.process(0.0, {}, {heard(0.0, 262, 20)}, "audio");
  att.process(1.0, {}, {heard(1.0, 262, 20, false)}, "audio");
  // Back 0.3 s later from 4 degrees away: the same sound (no stimulus), playing again.
  const auto back = att.process(1.3, {}, {heard(1.3, 262, 24)}, "audio");
  EXPECT_TRUE(back.stimuli.empty());
  EXPECT_TRUE(att.map().find("violin")->audio->playing);
  EXPECT_DOUBLE_EQ(att.map().find("violin")->audio->t, 0.0);  // the onset it continues
  // Silent again, and back after 0.8 s: a new onset.
  att.process(2.0, {}, {heard(2.0, 262, 24, false)}, "audio");
  EXPECT_TRUE(
      has(att.process(2.8, {}, {heard(2.8, 262, 24)}, "audio"), Stimulus::Kind::kOnset, "violin"));
  // After 0.2 s but from 40 degrees away: another source of that pitch, a new onset.
  att.process(3.0, {}, {heard(3.0, 262, 24, false)}, "audio");
  EXPECT_TRUE(
      has(att.process(3.2, {}, {heard(3.2, 262, -16)}, "audio"), Stimulus::Kind::kOnset, "violin"));
}

/// The audio fields of every map object that do not depend on when the rounds were (the
/// onset's round time does), for comparing two maps.
std::vector<std::tuple<std::string, double, bool, double>> audioRows(const AttentionMap& map) {
  std::vector<std::tuple<std::string, double, bool, double>> rows;
  for (const auto& o : map.objects)
    if (o.audio)
      rows.emplace_back(o.name, o.audio->azimuth_deg, o.audio->playing, o.audio->t_offset);
  return rows;
}

TEST(SelectiveAttention, EventsOfOneRoundApplyInTimeOrder) {
  // A short violin note (onset 1.0, offset 1.1) and the same note back 0.3 s later from the
  // same direction; a flute that starts and stops. Fed one event per round, and all in one
  // round collected out of order, the map must be the same.
  const std::vector<AuditoryObservation> events = {heard(1.0, 262, 20), heard(1.1, 262, 20, false),
                                                   heard(1.4, 262, 21), heard(1.2, 525, -30),
                                                   heard(1.3, 525, -30, false)};
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention per_event(paperKnowledge(), teacher, recognizer);
  std::vector<AuditoryObservation> sorted = events;
  std::sort(sorted.begin(), sorted.end(), [](const auto& x, const auto& y) { return x.t < y.t; });
  int onset_stimuli = 0;
  for (const auto& e : sorted) {
    const auto d = per_event.process(e.t, {}, {e}, "audio");
    onset_stimuli +=
        static_cast<int>(std::count_if(d.stimuli.begin(), d.stimuli.end(),
                                       [](auto& s) { return s.kind == Stimulus::Kind::kOnset; }));
  }
  EXPECT_EQ(onset_stimuli, 0);  // the violin's return is a resumption (0.3 s, 1 degree)

  SelectiveAttention one_round(paperKnowledge(), teacher, recognizer);
  std::vector<AuditoryObservation> shuffled = {events[4], events[1], events[2], events[0],
                                               events[3]};
  const auto d = one_round.process(1.4, {}, shuffled, "audio");
  EXPECT_FALSE(has(d, Stimulus::Kind::kOnset, "violin"));
  EXPECT_EQ(audioRows(one_round.map()), audioRows(per_event.map()));
  ASSERT_NE(one_round.map().find("violin"), nullptr);
  ASSERT_NE(one_round.map().find("flute"), nullptr);
  EXPECT_TRUE(one_round.map().find("violin")->audio->playing);
  EXPECT_DOUBLE_EQ(one_round.map().find("violin")->audio->t_offset, 1.1);
  // The flute's onset and offset in one round leave it silent, so its next onset within
  // reonset_s from the same direction is no new stimulus.
  EXPECT_FALSE(one_round.map().find("flute")->audio->playing);
  EXPECT_DOUBLE_EQ(one_round.map().find("flute")->audio->t_offset, 1.3);
  EXPECT_TRUE(one_round.process(1.6, {}, {heard(1.6, 525, -29)}, "audio").stimuli.empty());
}

TEST(SelectiveAttention, MotionIsAChiSquareTestOnTheLocalisationsCovariance) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  // Depth uncertain (sigma 10 cm along z), lateral precise (5 mm): 15 cm in depth is noise
  // (d^2 / (2 sigma_z^2) = 1.1), 3 cm sideways is motion (18).
  const auto with = [](VisualObservation v) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    c.diagonal() << 0.005 * 0.005, 0.005 * 0.005, 0.10 * 0.10;
    const Eigen::Matrix3d r = robot::ReportFrame::worldFromReportRotation();
    v.center_covariance = r * c * r.transpose();
    return v;
  };
  att.process(0.0, {with(seen(0.0, kSquare, {400, 300}, {0, 0, 200}))}, {}, "vision");
  EXPECT_FALSE(
      has(att.process(0.5, {with(seen(0.5, kSquare, {401, 300}, {0, 0, 215}))}, {}, "vision"),
          Stimulus::Kind::kMoved, "violin"));
  EXPECT_TRUE(
      has(att.process(1.0, {with(seen(1.0, kSquare, {410, 300}, {3, 0, 215}))}, {}, "vision"),
          Stimulus::Kind::kMoved, "violin"));
}

TEST(SelectiveAttention, EveryFocusChangeNamesTheStimulusThatCausedIt) {
  ScriptedTeacher teacher({{Question::Kind::kSound, 700.0, 0, "bell", {}}});
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  std::vector<Decision> ds;
  ds.push_back(att.process(0.0, {seen(0.0, kSquare, {400, 300}, {27, -38, 183})}, {}, "vision"));
  ds.push_back(att.process(1.0, {}, {heard(1.0, 525, -35)}, "audio"));
  ds.push_back(att.process(2.0, {}, {heard(2.0, 700, 40)}, "audio"));  // learned: a bell
  ds.push_back(att.process(9.0, {}, {heard(9.0, 262, 20)}, "audio"));
  int changes = 0;
  std::optional<std::string> previous;
  for (const auto& d : ds) {
    if (d.focus != previous) {
      ++changes;
      ASSERT_TRUE(d.focus_cause.has_value()) << d.t;
      EXPECT_TRUE(std::any_of(d.stimuli.begin(), d.stimuli.end(), [&](const Stimulus& s) {
        return s.kind == d.focus_cause->kind && s.object == d.focus_cause->object;
      }));
      EXPECT_EQ(d.log["focus_change"]["to"], *d.focus);
      EXPECT_EQ(d.focus_cause->object, *d.focus);  // here each change is toward its cause
    } else {
      EXPECT_FALSE(d.focus_cause.has_value());
    }
    previous = d.focus;
  }
  EXPECT_EQ(changes, 4);
  EXPECT_TRUE(has(ds[2], Stimulus::Kind::kLearned, "bell"));
  EXPECT_EQ(ds[2].focus_cause->kind, Stimulus::Kind::kNew);
}

TEST(SelectiveAttention, EveryDecisionIsAStructuredLogLine) {
  DecliningTeacher teacher;
  PolygonShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  const auto d = att.process(0.0, {seen(0.0, kSquare, {400, 300}, {27, -38, 183})}, {}, "vision");
  const auto line = nlohmann::json::parse(d.log.dump());  // one JSON line
  EXPECT_EQ(line["t"], 0.0);
  EXPECT_EQ(line["trigger"], "vision");
  ASSERT_EQ(line["changed"].size(), 1u);
  EXPECT_EQ(line["changed"][0]["name"], "violin");
  EXPECT_EQ(line["focus"]["name"], "violin");
  EXPECT_NEAR(line["focus"]["h_deg"].get<double>(), robot::attentionAngles({27, -38, 183}).h_deg,
              1e-9);
}

TEST(SelectiveAttention, AudioEventsBecomeReportFrameObservations) {
  audio::PitchTrack track;
  track.harmonic_numbers = {1, 2, 3};
  track.confidence = 0.8;
  audio::AudioEvent e{audio::AudioEvent::Type::kOnset, 3.0, 1, 525.0, -5.0, std::nullopt};
  // The head looks 30 degrees to the left: a sound 5 degrees left of the head is 35 left of ahead.
  const auto o = fromAudioEvent(e, track, 30.0);
  EXPECT_TRUE(o.onset);
  EXPECT_DOUBLE_EQ(o.azimuth_deg, -35.0);
  EXPECT_EQ(o.harmonics, track.harmonic_numbers);
  // Measured while the head turned, the samples' own yaws give the world direction: it wins
  // over the yaw at the time of the event.
  e.azimuth_world_deg = -20.0;
  EXPECT_DOUBLE_EQ(fromAudioEvent(e, track, 30.0).azimuth_deg, -20.0);
}

TEST(SelectiveAttention, GraphMatchingRecognisesTheShapesOfTheKnowledgeBase) {
  const KnowledgeBase kb = paperKnowledge();
  GraphShapeRecognizer graphs;
  PolygonShapeRecognizer polygons;
  // Rotated and scaled copies of the triangle and the square, and a pentagon.
  std::vector<cv::Point2d> tri;
  std::vector<cv::Point2d> sq;
  for (const auto& p : kTriangle)
    tri.emplace_back(100 + 3 * (p.x * 0.8 - p.y * 0.6), 50 + 3 * (p.x * 0.6 + p.y * 0.8));
  for (const auto& p : kSquare)
    sq.emplace_back(300 + 2 * (p.x * 0.96 - p.y * 0.28), 80 + 2 * (p.x * 0.28 + p.y * 0.96));
  std::vector<cv::Point2d> pent;
  for (int i = 0; i < 5; ++i)
    pent.emplace_back(200 + 30 * std::cos(2 * M_PI * i / 5), 200 + 30 * std::sin(2 * M_PI * i / 5));
  for (ShapeRecognizer* r : std::initializer_list<ShapeRecognizer*>{&graphs, &polygons}) {
    VisualObservation v;
    v.corners_left = tri;
    EXPECT_EQ(r->recognise(v, kb), std::optional<std::string>("triangle"));
    v.corners_left = sq;
    EXPECT_EQ(r->recognise(v, kb), std::optional<std::string>("rectangle"));
    v.corners_left = pent;
    EXPECT_EQ(r->recognise(v, kb), std::nullopt);
  }
  EXPECT_EQ(graphs.calls(), 3);
}

TEST(SelectiveAttention, TheSameFeaturesTwiceChangeNothing) {
  DecliningTeacher teacher;
  PolygonShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  const auto v = seen(0.0, kSquare, {400, 300}, {27, -38, 183});
  const auto first = att.process(0.0, {v}, {}, "vision");
  EXPECT_EQ(first.changed_keys.size(), 1u);
  EXPECT_EQ(recognizer.calls(), 1);
  auto again = v;
  again.t = 0.5;
  const auto second = att.process(0.5, {again}, {}, "vision");
  EXPECT_TRUE(second.changed_keys.empty());
  EXPECT_EQ(recognizer.calls(), 1);  // no recognition call
  EXPECT_EQ(att.recognitionCalls(), 1);
}

TEST(SelectiveAttention, AnInvisibleSoundEntersTheMapAndFusesWithItsShapeLater) {
  DecliningTeacher teacher;
  PolygonShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  att.process(0.0, {}, {heard(0.0, 525, -35)}, "audio");
  ASSERT_EQ(att.map().objects.size(), 1u);
  const MapObject flute = att.map().objects[0];
  EXPECT_EQ(flute.name, "flute");
  EXPECT_DOUBLE_EQ(flute.azimuth_deg, -35.0);
  EXPECT_FALSE(flute.localised_by_vision);
  att.process(1.0, {seen(1.0, kTriangle, {320, 240}, {-123, -39, 183})}, {}, "vision");
  ASSERT_EQ(att.map().objects.size(), 1u);
  const MapObject& fused = att.map().objects[0];
  EXPECT_EQ(fused.key, flute.key);
  EXPECT_TRUE(fused.localised_by_vision);
  EXPECT_NEAR(fused.azimuth_deg, robot::attentionAngles({-123, -39, 183}).h_deg,
              1e-9);  // vision replaces audio
  EXPECT_NEAR((fused.center_world -
               robot::ReportFrame(Eigen::Vector3d(0.1, 0, 1.2)).toWorldFromCm({-123, -39, 183}))
                  .norm(),
              0.0, 1e-9);
}

TEST(SelectiveAttention, LearnsFromATeacherAndPersistsTheKnowledge) {
  ScriptedTeacher teacher({{Question::Kind::kShape, 0.0, 3, "flute", {}},
                           {Question::Kind::kSound, 525.0, 0, "flute", {}}});
  PolygonShapeRecognizer recognizer;
  const fs::path file = fs::temp_directory_path() / "avsa_kb_learned.yaml";
  fs::remove(file);
  SelectiveAttention att(KnowledgeBase{}, teacher, recognizer, {}, file);
  att.process(0.0, {seen(0.0, kTriangle, {300, 200}, {-20, -30, 180})}, {}, "vision");
  EXPECT_EQ(teacher.questionsAsked(), 1);
  att.process(1.0, {}, {heard(1.0, 524.0, -6)}, "audio");
  EXPECT_EQ(teacher.questionsAsked(), 2);
  // Later occurrences are recognised without asking: a rotated, larger triangle elsewhere, the
  // same pitch again.
  std::vector<cv::Point2d> rotated;
  for (const auto& p : kTriangle)
    rotated.emplace_back(1.5 * (p.x * 0.6 - p.y * 0.8), 1.5 * (p.x * 0.8 + p.y * 0.6));
  att.process(2.0, {seen(2.0, rotated, {100, 100}, {40, -30, 200})}, {heard(2.0, 526.0, 8)},
              "audio+vision");
  EXPECT_EQ(teacher.questionsAsked(), 2);
  ASSERT_EQ(att.map().objects.size(), 1u);  // the sound and the shape are one object: the flute
  EXPECT_EQ(att.map().objects[0].name, "flute");
  ASSERT_TRUE(fs::exists(file));
  const KnowledgeBase loaded = KnowledgeBase::load(file);
  EXPECT_EQ(loaded, att.knowledge());
  ASSERT_NE(loaded.object("flute"), nullptr);
  EXPECT_FALSE(loaded.object("flute")->shape.empty());
  EXPECT_FALSE(loaded.object("flute")->sound.empty());
}

TEST(SelectiveAttention, InteractiveTeacherAsksOnTheTerminalAndSavesTheCrop) {
  std::istringstream in("violin\n");
  std::ostringstream out;
  const fs::path dir = fs::temp_directory_path() / "avsa_teacher_crops";
  fs::remove_all(dir);
  InteractiveTeacher teacher(in, out, dir);
  Question q{Question::Kind::kShape,
             1.5,
             "an unknown shape with 4 corners",
             0.0,
             4,
             cv::Mat(20, 30, CV_8UC3, cv::Scalar(10, 20, 30)),
             {}};
  EXPECT_EQ(teacher.ask(q), std::optional<std::string>("violin"));
  EXPECT_THAT(out.str(), ::testing::HasSubstr("unknown shape with 4 corners"));
  EXPECT_TRUE(fs::exists(dir / "question_1.png"));
  EXPECT_EQ(teacher.ask(q), std::nullopt);  // end of input: declined
}

TEST(KnowledgeBase, MalformedFilesNameTheFileLineAndField) {
  const auto write = [](const std::string& text) {
    const fs::path p = fs::temp_directory_path() / "avsa_kb_bad.yaml";
    std::ofstream(p) << text;
    return p;
  };
  const auto p1 = write("sounds:\n  - {name: high, f0_hz: loud}\n");
  EXPECT_THAT([&] { (void)KnowledgeBase::load(p1); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::AllOf(::testing::HasSubstr(p1.string() + ":2"),
                                   ::testing::HasSubstr("sounds[0].f0_hz: expected a number"))));
  const auto p2 = write("objects:\n  - {name: violin, shape: hexagon}\n");
  EXPECT_THAT([&] { (void)KnowledgeBase::load(p2); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::HasSubstr("objects[0].shape: expected the name of a shape")));
  const auto p3 = write("sounds: []\ncolours: [red]\n");
  EXPECT_THAT([&] { (void)KnowledgeBase::load(p3); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("knowledge.colours")));
  const auto p4 = write("sounds: [\n");
  EXPECT_THAT([&] { (void)KnowledgeBase::load(p4); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("YAML syntax")));
}

cv::Mat sceneFrame(int square_x, std::mt19937& gen, double noise) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(200, 198, 190));
  cv::rectangle(img, cv::Rect(square_x, 100, 24, 24), cv::Scalar(20, 20, 20), cv::FILLED);
  std::normal_distribution<double> n(0.0, noise);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      for (int k = 0; k < 3; ++k)
        img.at<cv::Vec3b>(y, x)[k] =
            cv::saturate_cast<unsigned char>(img.at<cv::Vec3b>(y, x)[k] + n(gen));
    }
  }
  return img;
}

TEST(VisionEventDetector, FirstFrameMovingObjectsAndStopsButNotNoise) {
  std::mt19937 gen(1);
  VisionEventDetector det;
  EXPECT_EQ(det.update(sceneFrame(100, gen, 3.0), false),
            std::optional<std::string>("first frame"));
  for (int i = 0; i < 20; ++i)
    EXPECT_FALSE(det.update(sceneFrame(100, gen, 3.0), false).has_value()) << i;  // noise alone
  EXPECT_EQ(det.update(sceneFrame(106, gen, 3.0), false),
            std::optional<std::string>("scene changed"));  // the object moved 6 px
  EXPECT_FALSE(det.update(sceneFrame(106, gen, 3.0), false).has_value());
  EXPECT_FALSE(
      det.update(sceneFrame(140, gen, 3.0), true).has_value());  // the robot moves: no event yet
  EXPECT_EQ(det.update(sceneFrame(140, gen, 3.0), false),
            std::optional<std::string>("robot stopped"));
}

}  // namespace
}  // namespace avsa::attention

namespace avsa::attention {
namespace {

AuditoryObservation heardNoise(double t, double az, bool onset = true) {
  AuditoryObservation o{t, onset, 0.0, {}, az, 1.0};
  o.broadband = true;
  return o;
}

// A sound without pitch has no name: from an object's direction (within the fusion angle) it
// is that object's sound (an onset of it); from elsewhere it is a new object there, which
// takes the focus (strong); its offset ends it and no sound with pitch.
TEST(SelectiveAttention, ASoundWithoutPitchIsTheObjectInItsDirectionOrANewOne) {
  DecliningTeacher teacher;
  GraphShapeRecognizer recognizer;
  SelectiveAttention att(paperKnowledge(), teacher, recognizer);
  att.process(0.0, {}, {heard(0.0, 262, 20)}, "audio");  // the violin, 20 degrees right
  ASSERT_NE(att.map().find("violin"), nullptr);
  // A clap 8 degrees from it: the violin's (no new object), while its pitch plays on.
  const auto near = att.process(1.0, {}, {heardNoise(1.0, 28)}, "audio");
  EXPECT_EQ(att.map().objects.size(), 1u);
  EXPECT_TRUE(has(near, Stimulus::Kind::kOnset, "violin")) << near.log.dump();
  // A noise 70 degrees left: a new object there, and the focus goes to it.
  const auto far = att.process(2.0, {}, {heardNoise(2.0, -70)}, "audio");
  const MapObject* noise = att.map().find("sound 1");
  ASSERT_NE(noise, nullptr);
  EXPECT_DOUBLE_EQ(noise->azimuth_deg, -70.0);
  EXPECT_TRUE(has(far, Stimulus::Kind::kNew, "sound 1"));
  ASSERT_TRUE(far.focus.has_value());
  EXPECT_EQ(*far.focus, "sound 1");
  // The violin's pitch ends: the noise plays on; the noise ends: it stops.
  att.process(2.5, {}, {heard(2.5, 262, 20, false)}, "audio");
  EXPECT_TRUE(att.map().find("sound 1")->audio->playing);
  att.process(3.0, {}, {heardNoise(3.0, -70, false)}, "audio");
  EXPECT_FALSE(att.map().find("sound 1")->audio->playing);
  // Another noise far from both: a second new object.
  att.process(4.0, {}, {heardNoise(4.0, 75)}, "audio");
  EXPECT_NE(att.map().find("sound 2"), nullptr);
}

}  // namespace
}  // namespace avsa::attention
