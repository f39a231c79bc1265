// This file is part of sportpose, a module in the style of OpenCV contrib.
// BVH import: the loader against an independent forward kinematics, rotation orders, position channels,
// malformed files, and the mapping to the 14 posing features.
#include <gtest/gtest.h>

#include "opencv2/sportpose.hpp"
#include "opencv2/sportpose/bvh.hpp"

#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <sys/stat.h>

#include "test_paths.hpp"

namespace {

using namespace cv;
using namespace cv::sportpose;

std::string testData(const std::string& name) { return sportpose_test::testDataDir() + "/bvh/" + name; }
std::string sharedData(const std::string& name) { return sportpose_test::sharedDataDir() + "/" + name; }
bool exists(const std::string& path)
{
    struct stat st;
    return stat(path.c_str(), &st) == 0;
}

std::string readText(const std::string& path)
{
    std::ifstream in(path.c_str(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// A reference CSV: header "Joint_x,Joint_y,Joint_z,...", one row per frame, BVH units.
struct Reference
{
    std::vector<std::string> joints;
    std::vector<std::vector<Vec3d> > frames;
};

Reference readReference(const std::string& path)
{
    Reference ref;
    std::ifstream in(path.c_str());
    std::string line;
    EXPECT_TRUE(static_cast<bool>(std::getline(in, line))) << path;
    std::stringstream header(line);
    std::string col;
    int k = 0;
    while (std::getline(header, col, ','))
    {
        if (k++ % 3 == 0)
            ref.joints.push_back(col.substr(0, col.size() - 2));  // strip "_x"
    }
    while (std::getline(in, line))
    {
        if (line.empty() || line == "\r")
            continue;
        std::stringstream row(line);
        std::vector<double> v;
        while (std::getline(row, col, ','))
            v.push_back(std::stod(col));
        EXPECT_EQ(v.size(), 3 * ref.joints.size());
        std::vector<Vec3d> p(ref.joints.size());
        for (size_t j = 0; j < p.size() && 3 * j + 2 < v.size(); ++j)
            p[j] = Vec3d(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
        ref.frames.push_back(p);
    }
    return ref;
}

// Largest distance (metres) between the loader's joints and the reference over the frames 0, step, 2 step, ...
double maxErrorMetres(const BvhClip& clip, const Reference& ref, double unit, int step)
{
    EXPECT_EQ(clip.frameCount(), (int)ref.frames.size());
    std::vector<int> index;
    for (const std::string& name : ref.joints)
    {
        index.push_back(clip.findJoint(name));
        EXPECT_GE(index.back(), 0) << name;
    }
    double worst = 0;
    for (int f = 0; f < clip.frameCount() && f < (int)ref.frames.size(); f += step)
    {
        const std::vector<Vec3d> p = bvhJointPositions(clip, f);
        for (size_t j = 0; j < index.size(); ++j)
            if (index[j] >= 0)
                worst = std::max(worst, norm(p[index[j]] - ref.frames[f][j]) * unit);
    }
    return worst;
}

TEST(Sportpose_Bvh, matches_reference_positions_cmu_13_32)
{
    const BvhClip clip = readBvh(testData("13_32_first100.bvh"));
    ASSERT_EQ(clip.joints.size(), 31u);
    EXPECT_EQ(clip.frameCount(), 100);
    EXPECT_NEAR(clip.frame_time, 0.0083333, 1e-12);
    const Reference ref = readReference(testData("13_32_first100_world_joint_positions.csv"));
    const double err = maxErrorMetres(clip, ref, 0.05644, 1);
    EXPECT_LT(err, 1e-4);
    std::cout << "13_32: max error vs reference " << err * 1000 << " mm over 100 frames" << std::endl;
}

TEST(Sportpose_Bvh, matches_reference_positions_cmu_golf_with_root_offset)
{
    // cmuGolf: non-zero root OFFSET together with absolute root positions (the positions replace it).
    const BvhClip clip = readBvh(testData("cmuGolf_first40.bvh"));
    ASSERT_EQ(clip.joints.size(), 59u);
    EXPECT_NE(clip.joints[0].offset, Vec3d());
    const Reference ref = readReference(testData("cmuGolf_first40_world_joint_positions.csv"));
    const double err = maxErrorMetres(clip, ref, 0.01, 1);
    EXPECT_LT(err, 1e-4);
    std::cout << "cmuGolf: max error vs reference " << err * 1000 << " mm over 40 frames" << std::endl;
}

TEST(Sportpose_Bvh, matches_reference_positions_bandai_kick)
{
    const std::string bvh = sharedData("mocap/bandai/dataset-1_kick_normal_001.bvh");
    const std::string csv =
        sharedData("mocap/reference-positions/DERIVED_dataset-1_kick_normal_001_world_joint_positions.csv");
    if (!exists(bvh) || !exists(csv))
        GTEST_SKIP() << "Bandai data (CC BY-NC, not shipped) not found at " << bvh;
    const BvhClip clip = readBvh(bvh);
    ASSERT_EQ(clip.joints.size(), 22u);
    for (const BvhJoint& j : clip.joints)
        EXPECT_EQ(j.channels.size(), 6u) << j.name;  // every joint with position channels
    const Reference ref = readReference(csv);
    const double err = maxErrorMetres(clip, ref, 0.01, 10);
    EXPECT_LT(err, 1e-4);
    std::cout << "Bandai kick: max error vs reference " << err * 1000 << " mm, every 10th frame" << std::endl;
}

TEST(Sportpose_Bvh, rotation_order_per_joint_is_intrinsic_in_channel_order)
{
    // Root turned Z 90 then X 90 (Rz * Rx); the child with X 90 then Y 90 (Rx * Ry); the right answers by hand.
    const std::string text =
        "HIERARCHY\n"
        "ROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        " JOINT b\n {\n  OFFSET 1 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n"
        "  End Site\n  {\n   OFFSET 0 0 1\n  }\n }\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.04\n"
        "1 2 3 90 90 0 90 90 0\n";
    const BvhClip clip = parseBvh(text, "synthetic");
    ASSERT_EQ(clip.joints.size(), 2u);
    EXPECT_EQ(clip.joints[0].channels[3], BVH_Z_ROTATION);
    EXPECT_EQ(clip.joints[1].first_channel, 6);
    const std::vector<Vec3d> p = bvhJointPositions(clip, 0);
    const std::vector<Vec3d> e = bvhEndSitePositions(clip, 0);
    // b = root + Rz90 Rx90 (1,0,0) = (1,2,3) + (0,1,0); reversed order (Rx Rz) would give (1,2,4).
    EXPECT_LT(norm(p[0] - Vec3d(1, 2, 3)), 1e-12);
    EXPECT_LT(norm(p[1] - Vec3d(1, 3, 3)), 1e-12);
    // end = b + Rz90 Rx90 Rx90 Ry90 (0,0,1) = b + (0,1,0); reversed child order (Ry Rx) would give (1,3,2).
    EXPECT_LT(norm(e[1] - Vec3d(1, 4, 3)), 1e-12);
    EXPECT_LT(norm(e[0] - p[0]), 1e-12);  // no End Site: the joint itself

    // The same rotations written in the opposite orders give the other (hand-computed) answers.
    std::string swapped = text;
    swapped.replace(swapped.find("Zrotation Xrotation Yrotation"), 29, "Xrotation Zrotation Yrotation");
    swapped.replace(swapped.find("Xrotation Yrotation Zrotation"), 29, "Yrotation Xrotation Zrotation");
    const BvhClip clip2 = parseBvh(swapped, "swapped");
    const std::vector<Vec3d> p2 = bvhJointPositions(clip2, 0);
    const std::vector<Vec3d> e2 = bvhEndSitePositions(clip2, 0);
    EXPECT_LT(norm(p2[1] - Vec3d(1, 2, 4)), 1e-12);
    // Rx90 Rz90 Ry90 Rx90 (0,0,1): Ry Rx (0,0,1) = (0,-1,0); Rz90 -> (1,0,0); Rx90 -> (1,0,0).
    EXPECT_LT(norm(e2[1] - (p2[1] + Vec3d(1, 0, 0))), 1e-12);
}

TEST(Sportpose_Bvh, position_channels_replace_the_offset)
{
    const std::string text =
        "HIERARCHY\nROOT r\n{\n OFFSET 100 200 300\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
        "Yrotation\n JOINT six\n {\n  OFFSET 10 20 30\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
        "Xrotation Yrotation\n  JOINT partial\n  {\n   OFFSET 5 6 7\n   CHANNELS 2 Yposition Xrotation\n"
        "   End Site\n   {\n    OFFSET 0 1 0\n   }\n  }\n }\n}\n"
        "MOTION\nFrames: 2\nFrame Time: 0.0333333\n"
        "1 2 3 0 0 0 4 5 6 0 0 0 -1 0\n"
        "1 2 3 0 0 0 4 5 6 0 0 0 -1 90\n";
    const BvhClip clip = parseBvh(text, "positions");
    const std::vector<Vec3d> p = bvhJointPositions(clip, 0);
    EXPECT_LT(norm(p[0] - Vec3d(1, 2, 3)), 1e-12);           // not (101, 202, 303)
    EXPECT_LT(norm(p[1] - Vec3d(5, 7, 9)), 1e-12);           // root + (4, 5, 6), not + (14, 25, 36)
    EXPECT_LT(norm(p[2] - Vec3d(10, 6, 16)), 1e-12);         // Y replaced by -1, X and Z from the OFFSET
    const std::vector<Vec3d> e = bvhEndSitePositions(clip, 1);
    EXPECT_LT(norm(e[2] - Vec3d(10, 6, 17)), 1e-12);         // Rx90 (0,1,0) = (0,0,1)
}

void expectParseError(const std::string& text, const std::string& expected_fragment)
{
    try
    {
        parseBvh(text, "broken.bvh");
        ADD_FAILURE() << "accepted: " << expected_fragment;
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("broken.bvh"), std::string::npos) << e.msg;
        EXPECT_NE(e.msg.find(expected_fragment), std::string::npos) << e.msg;
    }
}

TEST(Sportpose_Bvh, malformed_files_are_rejected_naming_file_and_line)
{
    const std::string head = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
                             " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.04\n";
    EXPECT_NO_THROW(parseBvh(head + "1 2 3\n4 5 6\n", "good.bvh"));
    expectParseError("", "line 1: the file ends");
    expectParseError(head + "1 2 3\n4 5\n", "line 15: frame 2 has 2 values, expected 3");
    expectParseError(head + "1 2 3\n4 5 6 7\n", "line 15: frame 2 has more than 3 values");
    expectParseError(head + "1 2 3\n", "the file ends after 1 of the 2 frames");
    expectParseError(head + "1 2 3\n4 x 6\n", "line 15: expected a finite number, found 'x'");
    expectParseError(head + "1 2 3\n4 nan 6\n", "line 15: expected a finite number");
    expectParseError(head + "1 2 3\n4 5 6\n7 8 9\n", "line 16: unexpected data");
    std::string bad_channel = head;
    bad_channel.replace(bad_channel.find("Yrotation"), 9, "Wrotation");
    expectParseError(bad_channel, "line 5: unknown channel 'Wrotation'");
    std::string bad_count = head;
    bad_count.replace(bad_count.find("CHANNELS 3"), 10, "CHANNELS 9");
    expectParseError(bad_count, "line 5: bad channel count");
    std::string no_brace = head;
    no_brace.replace(no_brace.find("{"), 1, "(");
    expectParseError(no_brace, "line 3: expected '{'");
    expectParseError(head.substr(0, head.find("MOTION")) + "MOTION\nFrames: -3\nFrame Time: 0.04\n",
                     "line 12: bad frame count");
    expectParseError(head.substr(0, head.find("}\nMOTION")), "the file ends where");
    // A real file cut anywhere before its last motion line is rejected (never a crash, never a silent success).
    const std::string real = readText(testData("13_32_first100.bvh"));
    const size_t last_line = real.rfind('\n', real.size() - 2);
    ASSERT_NE(last_line, std::string::npos);
    for (int k = 0; k < 60; ++k)
    {
        const size_t cut = (size_t)((double)last_line * k / 60.0);
        try
        {
            parseBvh(real.substr(0, cut), "broken.bvh");
            ADD_FAILURE() << "a file cut at byte " << cut << " was accepted";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(e.msg.find("broken.bvh, line "), std::string::npos) << e.msg;
        }
    }
    EXPECT_THROW(readBvh(testData("no_such_file.bvh")), cv::Exception);
}

TEST(Sportpose_Bvh, crlf_line_ends_and_zero_frames_are_read)
{
    const std::string lf = readText(testData("13_32_first100.bvh"));
    std::string crlf;
    for (char c : lf)
        crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    const BvhClip a = parseBvh(lf, "lf"), b = parseBvh(crlf, "crlf");
    ASSERT_EQ(a.frameCount(), b.frameCount());
    EXPECT_EQ(cv::norm(a.motion, b.motion, NORM_INF), 0.0);
    // Line numbers stay right with CRLF.
    try
    {
        parseBvh(crlf.substr(0, crlf.find("MOTION")) + "MOTION\r\nFrames: 1\r\nFrame Time: 0.01\r\n1 2\r\n", "crlf");
        ADD_FAILURE() << "accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("line 188: frame 1 has 2 values, expected 96"), std::string::npos) << e.msg;
    }
    const BvhClip empty = parseBvh(lf.substr(0, lf.find("MOTION")) + "MOTION\nFrames: 0\nFrame Time: 0.01\n", "empty");
    EXPECT_EQ(empty.frameCount(), 0);
    EXPECT_EQ(empty.joints.size(), 31u);
    EXPECT_THROW(bvhJointPositions(empty, 0), cv::Exception);
}

double dist(const std::vector<Vec3d>& f, int a, int b) { return norm(f[a] - f[b]); }

void checkFeatureSanity(const BvhClip& clip, const BvhFeatureMap& map, int step)
{
    std::vector<std::vector<Vec3d> > frames;
    for (int f = 0; f < clip.frameCount(); f += step)
        frames.push_back(bvhPosingFeatures(clip, f, map));
    ASSERT_FALSE(frames.empty());
    const int bones[][2] = {{FEATURE_L_HIP, FEATURE_L_KNEE},          {FEATURE_R_HIP, FEATURE_R_KNEE},
                            {FEATURE_L_KNEE, FEATURE_L_ANKLE},        {FEATURE_R_KNEE, FEATURE_R_ANKLE},
                            {FEATURE_L_SHOULDER, FEATURE_L_ELBOW},    {FEATURE_R_SHOULDER, FEATURE_R_ELBOW},
                            {FEATURE_L_ELBOW, FEATURE_L_WRIST},       {FEATURE_R_ELBOW, FEATURE_R_WRIST},
                            {FEATURE_L_HIP, FEATURE_R_HIP}};
    for (const auto& b : bones)
    {
        const double l0 = dist(frames[0], b[0], b[1]);
        EXPECT_GT(l0, 0.05) << clip.name << " " << posingFeatureName(b[0]) << "-" << posingFeatureName(b[1]);
        EXPECT_LT(l0, 0.6) << clip.name << " " << posingFeatureName(b[0]) << "-" << posingFeatureName(b[1]);
        for (const auto& f : frames)
            EXPECT_NEAR(dist(f, b[0], b[1]), l0, 1e-6) << clip.name;  // 1 um: rounding of the files
    }
    for (const auto& f : frames)
    {
        EXPECT_LT(norm(f[FEATURE_PELVIS] - 0.5 * (f[FEATURE_L_HIP] + f[FEATURE_R_HIP])), 1e-12);
        for (const Vec3d& p : f)
            EXPECT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
    }
    // The first frame of these clips is a standing pose: Z up, head 0.4-0.9 m above the pelvis, legs below it.
    const std::vector<Vec3d>& s = frames[0];
    const double head_above = s[FEATURE_HEAD][2] - s[FEATURE_PELVIS][2];
    EXPECT_GT(head_above, 0.4) << clip.name;
    EXPECT_LT(head_above, 0.9) << clip.name;
    EXPECT_LT(s[FEATURE_L_ANKLE][2], s[FEATURE_L_KNEE][2]) << clip.name;
    EXPECT_LT(s[FEATURE_L_KNEE][2], s[FEATURE_PELVIS][2]) << clip.name;
    EXPECT_GT(s[FEATURE_L_SHOULDER][2], s[FEATURE_PELVIS][2]) << clip.name;
}

TEST(Sportpose_Bvh, cmu_features_are_metric_z_up_with_rigid_bones)
{
    const BvhClip clip = readBvh(testData("13_32_first100.bvh"));
    const BvhFeatureMap map = bvhFeatureMap(clip);
    EXPECT_EQ(map.skeleton, "cmu");
    EXPECT_DOUBLE_EQ(map.unit, 0.05644);
    EXPECT_EQ(clip.joints[map.joints[FEATURE_L_HIP]].name, "LeftUpLeg");  // the femoral head, not LHipJoint
    EXPECT_EQ(clip.joints[map.joints[FEATURE_R_WRIST]].name, "RightHand");
    EXPECT_TRUE(map.head_uses_end_site);
    EXPECT_EQ(map.joints[FEATURE_PELVIS], -1);
    checkFeatureSanity(clip, map, 1);
    // The world frame is BVH (x, -z, y) scaled: check one point against the raw joint position.
    const std::vector<Vec3d> raw = bvhJointPositions(clip, 7);
    const std::vector<Vec3d> f = bvhPosingFeatures(clip, 7, map);
    const Vec3d knee = raw[map.joints[FEATURE_L_KNEE]];
    EXPECT_LT(norm(f[FEATURE_L_KNEE] - Vec3d(knee[0], -knee[2], knee[1]) * 0.05644), 1e-12);
    // A unit given by the caller is used as is.
    EXPECT_DOUBLE_EQ(bvhFeatureMap(clip, 0.06).unit, 0.06);
    EXPECT_EQ(bvhClipFeatures(clip).size(), 100u);

    const BvhClip golf = readBvh(testData("cmuGolf_first40.bvh"));
    const BvhFeatureMap golf_map = bvhFeatureMap(golf);
    EXPECT_EQ(golf_map.skeleton, "cmu");
    EXPECT_DOUBLE_EQ(golf_map.unit, 0.01);
    checkFeatureSanity(golf, golf_map, 1);
}

TEST(Sportpose_Bvh, unknown_skeleton_is_rejected)
{
    const std::string text = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n}\n"
                             "MOTION\nFrames: 1\nFrame Time: 0.04\n1 2 3\n";
    const BvhClip clip = parseBvh(text, "tiny.bvh");
    try
    {
        bvhFeatureMap(clip);
        ADD_FAILURE() << "accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("tiny.bvh"), std::string::npos) << e.msg;
        EXPECT_NE(e.msg.find("unknown skeleton"), std::string::npos) << e.msg;
    }
    EXPECT_THROW(bvhFeatureMap(clip, -1.0), cv::Exception);
    EXPECT_THROW(bvhJointPositions(clip, 1), cv::Exception);
}

TEST(Sportpose_Bvh, every_shared_clip_maps_with_its_documented_unit)
{
    const std::string dir = sharedData("mocap");
    if (!exists(dir + "/cmu/13_32.bvh"))
        GTEST_SKIP() << "shared motion capture not found at " << dir;
    struct Case { const char* file; const char* skeleton; double unit; };
    const Case cases[] = {
        {"cmu/13_32.bvh", "cmu", 0.05644},          {"cmu/13_39.bvh", "cmu", 0.05644},
        {"cmu/13_40.bvh", "cmu", 0.05644},          {"cmu/13_41.bvh", "cmu", 0.05644},
        {"cmu/13_42.bvh", "cmu", 0.05644},          {"cmu/131_01.bvh", "cmu-131", 0.05644},
        {"cmu/131_02.bvh", "cmu-131", 0.05644},     {"cmu/131_03.bvh", "cmu-131", 0.05644},
        {"cmu/scaled_131_01.bvh", "cmu-131", 1.0},  {"cmu/cmuGolf.bvh", "cmu", 0.01},
        {"cmu/martial_04.bvh", "daz", 0.01},        {"cmu/martial_07.bvh", "daz", 0.01},
        {"bandai/dataset-1_kick_normal_001.bvh", "bandai", 0.01},
        {"bandai/dataset-2_run_normal_001.bvh", "bandai", 0.01},
    };
    for (const Case& c : cases)
    {
        const std::string path = dir + "/" + c.file;
        if (!exists(path))
            continue;
        const BvhClip clip = readBvh(path);
        const BvhFeatureMap map = bvhFeatureMap(clip);
        EXPECT_EQ(map.skeleton, c.skeleton) << c.file;
        EXPECT_DOUBLE_EQ(map.unit, c.unit) << c.file;
        checkFeatureSanity(clip, map, std::max(1, clip.frameCount() / 20));
    }
}

}  // namespace
