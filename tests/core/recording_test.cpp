// tipcast/recording.hpp: recording directories of docs/recording-format.md, written and read back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "test_support.hpp"
#include "tipcast/recording.hpp"
#include "tipcast/sdk/image.hpp"

using namespace tipcast;
using ::testing::HasSubstr;
using tipcast_test::read_file;
using tipcast_test::TempDir;
using tipcast_test::write_file;
namespace fs = std::filesystem;

namespace {

Message msg(Time t, Payload p, Time t_avail = -1) {
  Message m;
  m.t = t;
  m.t_avail = t_avail < 0 ? t : t_avail;
  m.payload = std::move(p);
  return m;
}

cv::Mat frame(int k) {
  cv::Mat m(24, 32, CV_8UC1);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) m.at<unsigned char>(r, c) = static_cast<unsigned char>((r * 7 + c * 3 + k * 11) % 256);
  }
  return m;
}

/// A recording of one image topic, rig/camera, holding `frames` frames (frame(0), frame(1), ...).
void write_camera_recording(const std::string& dir, int frames) {
  RecordingMeta meta;
  meta.topics = {{"rig/camera", MessageType::image, ""}};
  RecordingWriter w(dir, meta);
  for (int k = 0; k < frames; ++k) w.write(0, msg(k, make_image(frame(k))));
}

bool pixel_equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

std::vector<Message> read_all(const std::string& dir, const RecordedTopic& topic, std::string* warning = nullptr) {
  RecordingTopicReader reader(dir, topic);
  std::vector<Message> out;
  while (auto m = reader.next()) out.push_back(std::move(*m));
  if (warning) *warning = reader.truncation_warning();
  return out;
}

void open_first_topic(const std::string& dir) {
  RecordingTopicReader reader(dir, read_recording_meta(dir).topics.at(0));
  (void)reader;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

RecordingMeta demo_meta() {
  RecordingMeta meta;
  meta.pipeline = "demo";
  meta.seed = 7;
  meta.topics = {
      {"rig/voltage", MessageType::scalar, ""},   {"rig/accel", MessageType::vector3, ""},
      {"rig/encoder", MessageType::count, ""},    {"rig/camera", MessageType::image, ""},
      {"rig/truth", MessageType::truth, ""},      {"fusion/estimate", MessageType::estimate, ""},
      {"predictor/out", MessageType::prediction, ""}, {"runtime/events", MessageType::event, ""},
  };
  return meta;
}

/// A scalar recording with the given CSV body after the header.
std::string scalar_recording(const TempDir& tmp, const std::string& body) {
  const std::string dir = (tmp / "rec").string();
  {
    RecordingMeta meta;
    meta.pipeline = "p";
    meta.topics = {{"rig/voltage", MessageType::scalar, ""}};
    RecordingWriter w(dir, meta);
  }
  std::ofstream(fs::path(dir) / "rig.voltage.csv", std::ios::app) << body;
  return dir;
}

}  // namespace

TEST(CoreRecording, TopicFileNames) {
  EXPECT_EQ(topic_file_name("rig/accel"), "rig.accel.csv");
  EXPECT_EQ(topic_file_name("runtime/events"), "runtime.events.csv");
  EXPECT_EQ(topic_file_name("a/b/c"), "a.b.c.csv");
}

TEST(CoreRecording, RoundTripEveryType) {
  TempDir tmp;
  const std::string dir = (tmp / "nested" / "rec").string();  // parents are created
  std::vector<cv::Mat> frames;
  {
    RecordingWriter w(dir, demo_meta());
    EXPECT_EQ(w.dir(), dir);
    EXPECT_EQ(w.topic_index("rig/accel"), 1);
    EXPECT_EQ(w.topic_index("nope"), -1);
    for (int k = 0; k < 5; ++k) {
      const Time t = k * 1'000'000 + 1;
      const double x = 0.1 * k + 1e-17;
      w.write(0, msg(t, Scalar{x}));
      w.write(1, msg(t, Vector3{x, -x, 1.0 / (k + 3)}));
      w.write(2, msg(t, Count{-k * 1000}));
      frames.push_back(frame(k));
      w.write(3, msg(t, make_image(frames.back()), t + 40'000'000));
      w.write(4, msg(t, Truth{x, 2 * x, 3 * x, 4 * x, 5 * x, 6 * x}));
      w.write(5, msg(t, Estimate{x, -x, x * x}));
      w.write(6, msg(t, Prediction{t + 150'000'000, x, 1e-300}));
      w.write(7, msg(t, make_event("param a.b = " + std::to_string(k) + ", \"quoted\"")));
    }
    w.write(99, msg(0, Scalar{1}));  // unknown topic index: ignored
    EXPECT_EQ(w.rows_written(), 40u);
  }

  const RecordingMeta meta = read_recording_meta(dir);
  EXPECT_EQ(meta.format, "tipcast-recording/1");
  EXPECT_EQ(meta.pipeline, "demo");
  EXPECT_EQ(meta.seed, 7u);
  ASSERT_EQ(meta.topics.size(), 8u);
  EXPECT_EQ(meta.topics[3].topic, "rig/camera");
  EXPECT_EQ(meta.topics[3].type, MessageType::image);
  EXPECT_EQ(meta.topics[3].file, "rig.camera.csv");

  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / "rig.camera" / name)) << name;
  }

  const auto voltage = read_all(dir, meta.topics[0]);
  const auto accel = read_all(dir, meta.topics[1]);
  const auto encoder = read_all(dir, meta.topics[2]);
  const auto camera = read_all(dir, meta.topics[3]);
  const auto truth = read_all(dir, meta.topics[4]);
  const auto estimate = read_all(dir, meta.topics[5]);
  const auto prediction = read_all(dir, meta.topics[6]);
  const auto events = read_all(dir, meta.topics[7]);
  for (const auto* v : {&voltage, &accel, &encoder, &camera, &truth, &estimate, &prediction, &events}) {
    ASSERT_EQ(v->size(), 5u);
  }
  for (int k = 0; k < 5; ++k) {
    const Time t = k * 1'000'000 + 1;
    const double x = 0.1 * k + 1e-17;
    EXPECT_EQ(voltage[k].t, t);
    EXPECT_EQ(voltage[k].t_avail, t);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(voltage[k].as<Scalar>().value), std::bit_cast<std::uint64_t>(x));
    EXPECT_EQ(accel[k].as<Vector3>().z, 1.0 / (k + 3));
    EXPECT_EQ(accel[k].as<Vector3>().y, -x);
    EXPECT_EQ(encoder[k].as<Count>().count, -k * 1000);
    EXPECT_EQ(camera[k].t, t);
    EXPECT_EQ(camera[k].t_avail, t + 40'000'000);
    EXPECT_TRUE(pixel_equal(camera[k].as<Image>().mat(), frames[k])) << "frame " << k;
    EXPECT_EQ(truth[k].as<Truth>().base_a, 6 * x);
    EXPECT_EQ(estimate[k].as<Estimate>().variance, x * x);
    EXPECT_EQ(prediction[k].as<Prediction>().t_target, t + 150'000'000);
    EXPECT_EQ(prediction[k].as<Prediction>().variance, 1e-300);
    EXPECT_EQ(events[k].as<Event>().str(), "param a.b = " + std::to_string(k) + ", \"quoted\"");
  }
}

TEST(CoreRecording, FilesAndHeadersFollowTheContract) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  {
    RecordingWriter w(dir, demo_meta());
    w.write(3, msg(1'000'000'000, make_image(frame(0)), 1'040'000'000));
    w.write(0, msg(2'500'000'000, Scalar{0.5}));
  }
  const auto first_line = [&](const std::string& file) {
    const std::string text = read_file(fs::path(dir) / file);
    return text.substr(0, text.find('\n'));
  };
  EXPECT_EQ(first_line("rig.voltage.csv"), "t,value");
  EXPECT_EQ(first_line("rig.accel.csv"), "t,x,y,z");
  EXPECT_EQ(first_line("rig.encoder.csv"), "t,count");
  EXPECT_EQ(first_line("rig.camera.csv"), "t,t_avail,file");
  EXPECT_EQ(first_line("rig.truth.csv"), "t,tip_w,tip_w_dot,tip_w_ddot,base_d,base_v,base_a");
  EXPECT_EQ(first_line("fusion.estimate.csv"), "t,value,rate,variance");
  EXPECT_EQ(first_line("predictor.out.csv"), "t,t_target,value,variance");
  EXPECT_EQ(read_file(fs::path(dir) / "rig.voltage.csv"), "t,value\n2.500000000,0.5\n");
  // The frame's file column is relative to the recording directory.
  EXPECT_EQ(read_file(fs::path(dir) / "rig.camera.csv"), "t,t_avail,file\n1.000000000,1.040000000,rig.camera/000000.png\n");
  const cv::Mat png = cv::imread((fs::path(dir) / "rig.camera" / "000000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(png.type(), CV_8UC1);  // 8-bit grayscale
  EXPECT_TRUE(pixel_equal(png, frame(0)));
  // Nothing else: no temporary files left behind.
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"meta.yaml", "rig.voltage.csv", "rig.accel.csv", "rig.encoder.csv",
                                          "rig.camera.csv", "rig.camera", "rig.truth.csv", "fusion.estimate.csv",
                                          "predictor.out.csv", "runtime.events.csv"}));
}

TEST(CoreRecording, MetaYamlContents) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  {
    RecordingMeta meta;
    meta.pipeline = "compare_predictors";
    meta.seed = 42;
    meta.topics = {{"rig/accel", MessageType::vector3, ""}, {"rig/camera", MessageType::image, ""}};
    RecordingWriter w(dir, meta);
    // meta.yaml exists from the start, so a recording cut short is still readable.
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / "meta.yaml"));
  }
  const YAML::Node root = YAML::LoadFile((fs::path(dir) / "meta.yaml").string());
  EXPECT_EQ(root["format"].as<std::string>(), "tipcast-recording/1");
  EXPECT_EQ(root["pipeline"].as<std::string>(), "compare_predictors");
  EXPECT_EQ(root["seed"].as<int>(), 42);
  ASSERT_TRUE(root["topics"].IsSequence());
  ASSERT_EQ(root["topics"].size(), 2u);
  EXPECT_EQ(root["topics"][0]["topic"].as<std::string>(), "rig/accel");
  EXPECT_EQ(root["topics"][0]["type"].as<std::string>(), "vector3");
  EXPECT_EQ(root["topics"][0]["file"].as<std::string>(), "rig.accel.csv");
  EXPECT_EQ(root["topics"][1]["topic"].as<std::string>(), "rig/camera");
  EXPECT_EQ(root["topics"][1]["type"].as<std::string>(), "image");
  EXPECT_EQ(root["topics"][1]["file"].as<std::string>(), "rig.camera.csv");
  EXPECT_TRUE(fs::is_directory(fs::path(dir) / "rig.camera"));
}

TEST(CoreRecording, HandWrittenMetaIsRead) {
  TempDir tmp;
  write_file(tmp / "meta.yaml",
             "format: tipcast-recording/1\n"
             "pipeline: bench\n"
             "seed: 3\n"
             "topics:\n"
             "  - {topic: rig/voltage, type: scalar}\n"  // file defaults to the topic's name
             "  - {topic: x/y, type: count, file: data/xy.csv}\n");
  const RecordingMeta meta = read_recording_meta(tmp.path().string());
  ASSERT_EQ(meta.topics.size(), 2u);
  EXPECT_EQ(meta.topics[0].file, "rig.voltage.csv");
  EXPECT_EQ(meta.topics[1].file, "data/xy.csv");
  EXPECT_EQ(meta.topics[1].type, MessageType::count);
}

TEST(CoreRecording, HalfWrittenLastRowIsIgnoredWithAWarning) {
  TempDir tmp;
  const std::string dir = scalar_recording(tmp, "0.001000000,1\n0.002000000,2\n0.003000000,3");
  std::string warning;
  const auto rows = read_all(dir, read_recording_meta(dir).topics[0], &warning);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].as<Scalar>().value, 2.0);
  EXPECT_THAT(warning, HasSubstr("rig.voltage.csv:4: half-written last row ignored"));

  // Cut in the middle of a number: the same.
  TempDir tmp2;
  const std::string dir2 = scalar_recording(tmp2, "0.001000000,1\n0.0020");
  const auto rows2 = read_all(dir2, read_recording_meta(dir2).topics[0], &warning);
  EXPECT_EQ(rows2.size(), 1u);
  EXPECT_THAT(warning, HasSubstr("half-written"));

  // A complete file has no warning; blank lines are skipped.
  TempDir tmp3;
  const std::string dir3 = scalar_recording(tmp3, "0.001000000,1\n\n0.002000000,2\n");
  EXPECT_EQ(read_all(dir3, read_recording_meta(dir3).topics[0], &warning).size(), 2u);
  EXPECT_EQ(warning, "");
}

TEST(CoreRecording, MalformedRowNamesFileAndLine) {
  TempDir tmp;
  const std::string dir = scalar_recording(tmp, "0.001000000,1\n0.002000000,oops\n0.003000000,3\n");
  RecordingTopicReader reader(dir, read_recording_meta(dir).topics[0]);
  ASSERT_TRUE(reader.next().has_value());
  const std::string e = error_of([&] { reader.next(); });
  const std::string file = (fs::path(dir) / "rig.voltage.csv").string();
  EXPECT_THAT(e, HasSubstr(file + ":3: "));
  EXPECT_THAT(e, HasSubstr("'value'"));

  TempDir tmp2;
  const std::string dir2 = scalar_recording(tmp2, "0.001000000\n");
  EXPECT_THAT(error_of([&] { read_all(dir2, read_recording_meta(dir2).topics[0]); }),
              HasSubstr("rig.voltage.csv:2: expected 2 columns, found 1"));
}

TEST(CoreRecording, BadHeaderOrMissingFileIsRefused) {
  TempDir tmp;
  const std::string dir = scalar_recording(tmp, "");
  write_file(fs::path(dir) / "rig.voltage.csv", "time,value\n1,1\n");
  EXPECT_THAT(error_of([&] { open_first_topic(dir); }),
              HasSubstr("rig.voltage.csv:1: header must start with t,value"));
  write_file(fs::path(dir) / "rig.voltage.csv", "");
  EXPECT_THAT(error_of([&] { open_first_topic(dir); }),
              HasSubstr("rig.voltage.csv:1: empty file"));
  fs::remove(fs::path(dir) / "rig.voltage.csv");
  EXPECT_THAT(error_of([&] { open_first_topic(dir); }),
              HasSubstr("rig.voltage.csv: cannot open"));
}

TEST(CoreRecording, UnsafeMetaIsRefused) {
  for (const std::string& file : {std::string("../outside.csv"), std::string("/etc/passwd"),
                                  std::string("sub/../../x.csv")}) {
    TempDir tmp;
    write_file(tmp / "meta.yaml",
               "format: tipcast-recording/1\n"
               "topics:\n"
               "  - {topic: rig/voltage, type: scalar, file: \"" + file + "\"}\n");
    const std::string e = error_of([&] { read_recording_meta(tmp.path().string()); });
    EXPECT_THAT(e, HasSubstr("meta.yaml:3: file '" + file + "' must be a path inside the recording")) << file;
  }
}

TEST(CoreRecording, UnsafeFramePathIsRefused) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  write_camera_recording(dir, 0);
  cv::imwrite((tmp / "secret.png").string(), frame(1));
  std::ofstream(fs::path(dir) / "rig.camera.csv", std::ios::app) << "0.000000000,0.000000000,../secret.png\n";
  const std::string e = error_of([&] { read_all(dir, read_recording_meta(dir).topics[0]); });
  EXPECT_THAT(e, HasSubstr("rig.camera.csv:2: "));
  EXPECT_THAT(e, HasSubstr("outside the recording"));
}

TEST(CoreRecording, MissingOrBrokenFrameIsAnError) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  write_camera_recording(dir, 2);
  fs::remove(fs::path(dir) / "rig.camera" / "000001.png");
  RecordingTopicReader reader(dir, read_recording_meta(dir).topics[0]);
  ASSERT_TRUE(reader.next().has_value());
  EXPECT_THAT(error_of([&] { reader.next(); }), HasSubstr("rig.camera.csv:3: frame file 'rig.camera/000001.png' is missing"));
}

// A recording is untrusted input: frames are PNG only, and their size is checked before
// anything is decoded (kMaxFrameBytes, kMaxFramePixels).
TEST(CoreRecording, FramesMustBePngsOfBoundedSize) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  write_camera_recording(dir, 1);
  const fs::path png = fs::path(dir) / "rig.camera" / "000000.png";
  const auto first_error = [&] {
    return error_of([&] { read_all(dir, read_recording_meta(dir).topics[0]); });
  };
  ASSERT_EQ(first_error(), "");
  std::string bytes;
  {
    std::ifstream in(png, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  // OpenCV would decode a PGM (or a BMP, a TIFF...) under the .png name; a recording never holds one.
  std::vector<unsigned char> pgm;
  ASSERT_TRUE(cv::imencode(".pgm", frame(0), pgm));
  write_file(png, std::string(pgm.begin(), pgm.end()));
  EXPECT_THAT(first_error(), HasSubstr("rig.camera.csv:2: frame file 'rig.camera/000000.png' is not a PNG file"));

  // The header of a small file declaring 65536 x 65536 pixels (4 GiB once decoded).
  std::string bomb = bytes;
  for (const std::size_t at : {16u, 20u}) bomb.replace(at, 4, std::string("\x00\x01\x00\x00", 4));
  write_file(png, bomb);
  EXPECT_THAT(first_error(), HasSubstr("frame file 'rig.camera/000000.png' declares 65536 x 65536 pixels (at most 16777216)"));

  std::string big = bytes;
  big.resize(kMaxFrameBytes + 1, '\0');
  write_file(png, big);
  EXPECT_THAT(first_error(), HasSubstr("frame file 'rig.camera/000000.png' has 67108865 bytes (at most 67108864)"));

  write_file(png, bytes.substr(0, bytes.size() / 2));
  EXPECT_THAT(first_error(), HasSubstr("frame file 'rig.camera/000000.png' is not a readable PNG image"));
}

TEST(CoreRecording, BadMetaIsRefusedWithItsPlace) {
  const auto meta_error = [](const std::string& text) {
    TempDir tmp;
    write_file(tmp / "meta.yaml", text);
    return error_of([&] { read_recording_meta(tmp.path().string()); });
  };
  EXPECT_THAT(meta_error("format: tipcast-recording/2\ntopics: []\n"),
              HasSubstr("meta.yaml:1: unsupported format 'tipcast-recording/2'"));
  EXPECT_THAT(meta_error("topics: []\n"), HasSubstr("no 'format'"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\n"), HasSubstr("'topics' must be a list"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\ntopics:\n  - {topic: a/b, type: vector4}\n"),
              HasSubstr("meta.yaml:3: unknown type 'vector4'"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\ntopics:\n  - {topic: a/b, type: any}\n"), HasSubstr("unknown type 'any'"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\ntopics:\n  - {topic: a/b}\n"), HasSubstr("needs 'topic' and 'type'"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\ntopics:\n  - {topic: a/b, type: scalar}\n  - {topic: a/b, type: count}\n"),
              HasSubstr("meta.yaml:4: topic 'a/b' is listed twice"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\ntopics:\n  - {topic: a/b, type: scalar, file: x.csv}\n"
                         "  - {topic: c/d, type: scalar, file: ./x.csv}\n"),
              HasSubstr("meta.yaml:4: file './x.csv' of topic 'c/d' is already the file of topic 'a/b'"));
  EXPECT_THAT(meta_error("format: tipcast-recording/1\nseed: -1\ntopics: []\n"), HasSubstr("meta.yaml:2: seed"));
  EXPECT_THAT(meta_error("format: [unclosed\n"), HasSubstr("meta.yaml:"));
  TempDir empty;
  EXPECT_THAT(error_of([&] { read_recording_meta(empty.path().string()); }), HasSubstr("meta.yaml not found"));
}

TEST(CoreRecording, WritesAfterCloseAreIgnoredAndFlushIsSafe) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  RecordingMeta meta;
  meta.topics = {{"a/b", MessageType::scalar, ""}};
  RecordingWriter w(dir, meta);
  w.write(0, msg(1, Scalar{1}));
  w.flush();
  EXPECT_EQ(read_file(fs::path(dir) / "a.b.csv"), "t,value\n0.000000001,1\n");  // flushed rows are whole rows
  w.close();
  w.write(0, msg(2, Scalar{2}));
  w.close();
  EXPECT_EQ(read_file(fs::path(dir) / "a.b.csv"), "t,value\n0.000000001,1\n");
  EXPECT_EQ(w.rows_written(), 1u);
}

// The output directory's problems are refused with the system's reason, before anything
// is written (prepare_recording_dir, which the writer's constructor calls too).
TEST(CoreRecording, UncreatableDirectoryIsAnErrorWithTheSystemsReason) {
  TempDir tmp;
  write_file(tmp / "file", "x");
  RecordingMeta meta;
  meta.topics = {{"a/b", MessageType::scalar, ""}};
  const std::string under_file = (tmp / "file" / "rec").string();
  EXPECT_EQ(error_of([&] { RecordingWriter w(under_file, meta); }),
            under_file + ": cannot create recording directory: Not a directory");
  EXPECT_EQ(error_of([&] { prepare_recording_dir("/proc/x", false); }),
            "/proc/x: cannot create recording directory: No such file or directory");
  EXPECT_EQ(error_of([&] { prepare_recording_dir((tmp / "file").string(), true); }),
            (tmp / "file").string() + ": exists and is not a directory");
  EXPECT_EQ(error_of([&] { prepare_recording_dir("", false); }), "recording directory: empty path");
  if (geteuid() != 0) {  // root may write anywhere
    fs::create_directories(tmp / "ro");
    fs::permissions(tmp / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_EQ(error_of([&] { prepare_recording_dir((tmp / "ro" / "rec").string(), false); }),
              (tmp / "ro" / "rec").string() + ": cannot create recording directory: Permission denied");
    fs::permissions(tmp / "ro", fs::perms::owner_all);
  }
}

// Issue 16, item 7: a 0.5 s run recorded into a 2 s run's directory used to overwrite it
// silently and leave the 2 s run's extra frames. Pass: without overwrite the second
// recording is refused before anything in the directory changes; with overwrite the
// directory holds the second recording alone (no stale frame, no stale file).
TEST(CoreRecording, ExistingRecordingIsRefusedUnlessOverwriteWhichEmptiesItFirst) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  write_camera_recording(dir, 12);
  write_file(fs::path(dir) / "notes.txt", "from the first run\n");
  const auto before = tipcast_test::read_tree(dir);
  RecordingMeta meta;
  meta.topics = {{"rig/camera", MessageType::image, ""}};
  const std::string refused = dir + ": already holds a recording (meta.yaml); refusing to overwrite it without --overwrite";
  EXPECT_EQ(error_of([&] { prepare_recording_dir(dir, false); }), refused);
  EXPECT_EQ(error_of([&] { RecordingWriter w(dir, meta); }), refused);
  EXPECT_TRUE(tipcast_test::read_tree(dir) == before) << "a refused recording changed the directory";

  prepare_recording_dir(dir, true);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_TRUE(fs::is_empty(dir));
  write_camera_recording(dir, 12);
  {
    RecordingWriter w(dir, meta, RecordingOptions{.overwrite = true});
    for (int k = 0; k < 3; ++k) w.write(0, msg(k, make_image(frame(100 + k))));
  }
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) files.insert(fs::relative(e.path(), dir).string());
  EXPECT_EQ(files, (std::set<std::string>{"meta.yaml", "rig.camera.csv", "rig.camera", "rig.camera/000000.png",
                                          "rig.camera/000001.png", "rig.camera/000002.png"}));
  const auto back = read_all(dir, read_recording_meta(dir).topics.at(0));
  ASSERT_EQ(back.size(), 3u);
  EXPECT_TRUE(pixel_equal(std::get<Image>(back[2].payload).mat(), frame(102)));
}

// An empty directory is as good as a new one; a directory that is not a recording is never
// written into, and never emptied even when asked to overwrite (`--record ~ --overwrite`).
TEST(CoreRecording, OverwriteNeverEmptiesADirectoryThatIsNotARecording) {
  TempDir tmp;
  RecordingMeta meta;
  meta.topics = {{"a/b", MessageType::scalar, ""}};
  fs::create_directories(tmp / "empty");
  EXPECT_NO_THROW(RecordingWriter((tmp / "empty").string(), meta));
  EXPECT_TRUE(fs::exists(tmp / "empty" / "meta.yaml"));

  const fs::path home = tmp / "home";
  write_file(home / "thesis.tex", "years of work\n");
  fs::create_directories(home / "photos");
  for (const bool overwrite : {false, true}) {
    EXPECT_EQ(error_of([&] { prepare_recording_dir(home.string(), overwrite); }),
              home.string() + ": is not empty and is not a tipcast recording (no meta.yaml); refusing to " +
                  (overwrite ? "empty it" : "write into it"));
  }
  // A meta.yaml of something else is not a recording's either.
  write_file(home / "meta.yaml", "format: jekyll-site\n");
  EXPECT_THAT(error_of([&] { RecordingWriter w(home.string(), meta, RecordingOptions{.overwrite = true}); }),
              HasSubstr("refusing to empty it"));
  write_file(home / "meta.yaml", "format: [unclosed\n");
  EXPECT_THAT(error_of([&] { prepare_recording_dir(home.string(), true); }), HasSubstr("refusing to empty it"));
  EXPECT_EQ(read_file(home / "thesis.tex"), "years of work\n");
  EXPECT_TRUE(fs::is_directory(home / "photos"));
}

// Issue 16, item 6: a slow topic's rows waited in their 64 KiB buffer for minutes. Pass: a
// row of a slow topic reaches the file within the flush interval without flush() being
// called, while a fast topic's rows still go in blocks (write(2) calls: the header, one per
// 64 KiB, at most one per flush interval; never one per row).
TEST(CoreRecording, EveryTopicReachesTheFileWithinTheFlushIntervalFastTopicsInBlocks) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  RecordingMeta meta;
  meta.topics = {{"slow/status", MessageType::scalar, ""}, {"fast/accel", MessageType::vector3, ""}};
  const RecordingOptions options{.flush_interval = std::chrono::milliseconds(100)};
  RecordingWriter w(dir, meta, options);
  const fs::path slow = fs::path(dir) / "slow.status.csv";
  const auto start = std::chrono::steady_clock::now();
  w.write(0, msg(1'000'000'000, Scalar{0.5}));
  // Wait for the row (up to 5 s: a loaded machine may schedule the flusher late).
  while (read_file(slow) == "t,value\n" && std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(read_file(slow), "t,value\n1.000000000,0.5\n");
  EXPECT_LT(waited_s, 1.0) << "the slow topic's row took " << waited_s << " s to reach its file";

  const auto fast_start = std::chrono::steady_clock::now();
  constexpr int kRows = 20000;
  for (int i = 0; i < kRows; ++i) w.write(1, msg(i * 90'909LL, Vector3{0.1 * i, 1.65, 2.0}));
  const double fast_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - fast_start).count();
  w.flush();
  const auto bytes = fs::file_size(fs::path(dir) / "fast.accel.csv");
  const auto writes = w.file_writes(1);
  const double bound = 1 + static_cast<double>(bytes) / (64 * 1024) + 1 + fast_s / 0.1 + 1;
  EXPECT_LE(static_cast<double>(writes), bound) << bytes << " bytes in " << fast_s << " s";
  EXPECT_LT(writes, kRows / 100u);
  w.close();
  EXPECT_EQ(read_all(dir, read_recording_meta(dir).topics.at(1)).size(), static_cast<std::size_t>(kRows));
}

// A full disk in the middle of a recording, made with a 32 KiB file-size limit (write(2)
// then fails with EFBIG, SIGXFSZ ignored), as a full disk makes it fail with ENOSPC.
// Pass: the failed write throws naming the file and the cause; later writes to that file
// are ignored and close() does not throw again; the file keeps exactly the bytes written
// before, and reads back as its whole rows with at most a cut last row; another topic's
// file is untouched.
TEST(CoreRecording, FullDiskStopsTheFileAndKeepsItsWholeRows) {
  TempDir tmp;
  const std::string dir = (tmp / "rec").string();
  RecordingMeta meta;
  meta.topics = {{"a/x", MessageType::scalar, ""}, {"b/y", MessageType::scalar, ""}};
  RecordingWriter w(dir, meta);
  std::string error;
  std::size_t written = 0;
  {
    struct rlimit old {};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old;
    small.rlim_cur = 32 * 1024;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    try {
      for (; written < 100000; ++written) w.write(0, msg(static_cast<Time>(written) * 1000, Scalar{0.5 * static_cast<double>(written)}));
    } catch (const std::exception& e) {
      error = e.what();
    }
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
  }
  const fs::path csv = fs::path(dir) / "a.x.csv";
  EXPECT_EQ(error, csv.string() + ": write failed (File too large); the recording keeps the rows written before");
  EXPECT_NO_THROW(w.write(0, msg(1, Scalar{1})));
  w.write(1, msg(5, Scalar{5}));
  EXPECT_NO_THROW(w.close());
  EXPECT_EQ(fs::file_size(csv), 32u * 1024u);
  const std::string text = read_file(csv);
  const auto rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) - 1;
  std::string warning;
  const auto topics = read_recording_meta(dir).topics;
  const auto back = read_all(dir, topics.at(0), &warning);
  ASSERT_EQ(back.size(), rows);
  EXPECT_GT(rows, 1000u);
  EXPECT_LT(rows, written);
  for (std::size_t i = 0; i < rows; ++i) ASSERT_EQ(std::get<Scalar>(back[i].payload).value, 0.5 * static_cast<double>(i));
  EXPECT_EQ(warning.empty(), text.back() == '\n');
  EXPECT_EQ(read_all(dir, topics.at(1)).size(), 1u);
}

// A disk already full when the recording starts (a file-size limit of 0: the first
// write(2), of the first topic's header, fails with EFBIG, SIGXFSZ ignored, as a full disk
// makes it fail with ENOSPC). Pass: the writer refuses to start, naming the file and the
// cause, and leaves no meta.yaml.
TEST(CoreRecording, FullDiskAtTheStartIsAClearError) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  RecordingMeta meta;
  meta.topics = {{"a/x", MessageType::scalar, ""}};
  std::string error;
  {
    struct rlimit old {};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit none = old;
    none.rlim_cur = 0;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &none), 0);
    error = error_of([&] { RecordingWriter w(dir.string(), meta); });
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
  }
  EXPECT_EQ(error, (dir / "a.x.csv").string() +
                       ": write failed (File too large); the recording keeps the rows written before");
  EXPECT_FALSE(fs::exists(dir / "meta.yaml"));
}
