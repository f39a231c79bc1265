// This file is part of sportpose, a module in the style of OpenCV contrib.
// BVH export (doc/bvh.md): export -> import -> FK gives back the model's joints; the file's layout, axes and
// units; any clip the reader returns writes back to itself; bad input; Blender reads it (when installed).
#include <gtest/gtest.h>

#include "opencv2/sportpose/bvh.hpp"
#include "opencv2/sportpose/interpolation.hpp"

#include <cstdio>
#include <map>
#include <random>
#include <sstream>

#include "cli_runner.hpp"
#include "test_files.hpp"
#include "test_paths.hpp"

namespace {

using namespace cv;
using namespace cv::sportpose;
using namespace sportpose_test;

Vec4d randomQuaternion(std::mt19937& rng)
{
    std::normal_distribution<double> n(0.0, 1.0);
    Vec4d q(n(rng), n(rng), n(rng), n(rng));
    return q * (1.0 / norm(q));
}

// Any rotation of every joint: the export must not care whether a pose is feasible.
std::vector<BodyPose> randomPoses(std::mt19937& rng, int count)
{
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    std::vector<BodyPose> poses(count);
    for (BodyPose& p : poses)
    {
        p.root_position = Vec3d(u(rng), u(rng), 1 + 0.1 * u(rng));
        for (int j = 0; j < JOINT_COUNT; ++j)
            p.setRotation(j, randomQuaternion(rng));
    }
    return poses;
}

double maxDistance(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b)
{
    EXPECT_EQ(a.size(), b.size());
    double d = 0;
    for (size_t i = 0; i < a.size() && i < b.size(); ++i)
        d = std::max(d, norm(a[i] - b[i]));
    return d;
}

TEST(Sportpose_BvhExport, exportImportForwardKinematicsGivesTheModelsJoints)
{
    std::mt19937 rng(7);
    const BodyDimensions body(1.83);
    std::vector<BodyPose> poses = randomPoses(rng, 200);
    poses.push_back(BodyPose::rest(body));
    const BvhClip clip = parseBvh(formatBvh(bvhFromPoses(body, poses, 1.0 / 25)), "exported");
    const BvhFeatureMap map = bvhFeatureMap(clip);
    EXPECT_EQ(map.skeleton, "sportpose");
    EXPECT_DOUBLE_EQ(map.unit, 0.01);
    double worst_feature = 0, worst_joint = 0;
    for (int f = 0; f < (int)poses.size(); ++f)
    {
        const BodyKinematics truth = forwardKinematics(body, poses[f]);
        worst_feature = std::max(worst_feature, maxDistance(bvhPosingFeatures(clip, f, map), truth.features));
        std::vector<Vec3d> joints;
        for (const Vec3d& p : bvhJointPositions(clip, f))
            joints.push_back(bvhToWorld(p, 0.01));
        worst_joint = std::max(worst_joint, maxDistance(joints, truth.positions));
    }
    std::cout << "[ BVH      ] round trip over " << poses.size() << " random poses: features within "
              << worst_feature * 1e3 << " mm, joints within " << worst_joint * 1e3 << " mm\n";
    EXPECT_LT(worst_feature, 1e-4);  // the 0.1 mm; 6 decimals of cm and degrees give about 1e-7 m
    EXPECT_LT(worst_joint, 1e-4);
}

TEST(Sportpose_BvhExport, eulerSingularitiesRoundTrip)
{
    // The middle angle at exactly +-90 degrees (root: about X; joints: about Y), where only a sum is defined.
    const BodyDimensions body;
    std::vector<BodyPose> poses;
    for (double sign : {1.0, -1.0})
        for (int axis = 0; axis < 3; ++axis)
        {
            BodyPose p = BodyPose::rest(body);
            Vec3d a(0, 0, 0);
            a[axis] = sign * CV_PI / 2;
            const Vec4d q = quaternionFromRvec(a);
            for (int j = 0; j < JOINT_COUNT; ++j)
                p.setRotation(j, q);
            poses.push_back(p);
        }
    const BvhClip clip = parseBvh(formatBvh(bvhFromPoses(body, poses, 0.04)));
    const BvhFeatureMap map = bvhFeatureMap(clip);
    for (int f = 0; f < (int)poses.size(); ++f)
        EXPECT_LT(maxDistance(bvhPosingFeatures(clip, f, map), posingFeatures(body, poses[f])), 1e-4) << f;
}

TEST(Sportpose_BvhExport, fileHasTheContractsLayoutAxesAndUnits)
{
    const BodyDimensions body(1.75);
    BodyPose pose = BodyPose::rest(body);
    pose.root_position = Vec3d(2.0, 3.0, pose.root_position[2]);
    const std::string text = formatBvh(bvhFromPoses(body, {pose, pose, pose}, 1.0 / 30, "p1"));
    EXPECT_EQ(text.rfind("HIERARCHY\nROOT pelvis\n", 0), 0u);
    EXPECT_NE(text.find("Frames: 3\n"), std::string::npos);
    EXPECT_NE(text.find("Frame Time: 0.0333333333333333\n"), std::string::npos);
    const BvhClip clip = parseBvh(text);
    ASSERT_EQ((int)clip.joints.size(), (int)JOINT_COUNT);
    EXPECT_EQ(clip.joints[0].channels.size(), 6u);
    for (int j = 1; j < JOINT_COUNT; ++j)
    {
        EXPECT_EQ(clip.joints[j].name, jointName(j));
        EXPECT_EQ(clip.joints[j].parent, jointParent(j));
        ASSERT_EQ(clip.joints[j].channels.size(), 3u);
        for (int c : clip.joints[j].channels)
            EXPECT_GE(c, (int)BVH_X_ROTATION);
    }
    EXPECT_TRUE(clip.joints[JOINT_HEAD].has_end_site);
    EXPECT_TRUE(clip.joints[JOINT_L_WRIST].has_end_site);
    EXPECT_TRUE(clip.joints[JOINT_R_ANKLE].has_end_site);
    // Y up and centimetres: BVH (x, y, z) = 100 * world (x, z, -y).
    const std::vector<Vec3d> p = bvhJointPositions(clip, 1);
    EXPECT_NEAR(p[JOINT_PELVIS][0], 200.0, 1e-6);
    EXPECT_NEAR(p[JOINT_PELVIS][1], 100.0 * pose.root_position[2], 1e-6);
    EXPECT_NEAR(p[JOINT_PELVIS][2], -300.0, 1e-6);
    EXPECT_GT(p[JOINT_HEAD][1], p[JOINT_PELVIS][1] + 40);
    EXPECT_LT(p[JOINT_L_ANKLE][1], p[JOINT_L_KNEE][1]);
}

TEST(Sportpose_BvhExport, aClipTheReaderReturnsWritesBackToItself)
{
    for (const char* name : {"13_32_first100.bvh", "cmuGolf_first40.bvh"})
    {
        const BvhClip a = readBvh(testDataDir() + "/bvh/" + name);
        const BvhClip b = parseBvh(formatBvh(a), name);
        ASSERT_EQ(a.joints.size(), b.joints.size()) << name;
        for (size_t j = 0; j < a.joints.size(); ++j)
        {
            EXPECT_EQ(a.joints[j].name, b.joints[j].name);
            EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
            EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
            EXPECT_EQ(a.joints[j].has_end_site, b.joints[j].has_end_site);
            EXPECT_LT(norm(a.joints[j].offset - b.joints[j].offset), 1e-6);
            EXPECT_LT(norm(a.joints[j].end_site - b.joints[j].end_site), 1e-6);
        }
        EXPECT_NEAR(a.frame_time, b.frame_time, 1e-12) << name;
        ASSERT_EQ(a.motion.size(), b.motion.size()) << name;
        EXPECT_LT(cv::norm(a.motion, b.motion, NORM_INF), 1e-6) << name;
    }
}

TEST(Sportpose_BvhExport, playerOfAReconstructionAndBadInput)
{
    const BodyDimensions body;
    ReconstructionPlayer player;
    player.id = "p7";
    player.body = body;
    EXPECT_THROW(bvhFromPlayer(player, 25), cv::Exception);  // nothing solved
    for (int f = 0; f < 5; ++f)
    {
        ReconstructionPlayerFrame frame;
        frame.frame = f;
        frame.pose = BodyPose::rest(body);
        frame.pose.root_position[0] = 0.1 * f;
        player.frames.push_back(frame);
    }
    const BvhClip clip = bvhFromPlayer(player, 25);
    EXPECT_EQ(clip.name, "p7");
    EXPECT_EQ(clip.frameCount(), 5);
    EXPECT_DOUBLE_EQ(clip.frame_time, 0.04);
    EXPECT_THROW(bvhFromPlayer(player, 0), cv::Exception);

    EXPECT_THROW(bvhFromPoses(body, {}, 0.04), cv::Exception);
    EXPECT_THROW(bvhFromPoses(body, {BodyPose()}, 0), cv::Exception);
    EXPECT_THROW(bvhFromPoses(body, {BodyPose()}, std::numeric_limits<double>::infinity()), cv::Exception);
    BodyPose nan_pose = BodyPose::rest(body);
    nan_pose.root_position[1] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(bvhFromPoses(body, {nan_pose}, 0.04), cv::Exception);
    BodyPose zero = BodyPose::rest(body);
    zero.rotations.assign(JOINT_COUNT, Vec4d(1, 0, 0, 0));
    zero.rotations[JOINT_L_KNEE] = Vec4d(0, 0, 0, 0);
    EXPECT_THROW(bvhFromPoses(body, {zero}, 0.04), cv::Exception);

    // A clip out of the reader's layout is refused before anything is written.
    BvhClip broken = clip;
    broken.motion = clip.motion.clone();  // a BvhClip copy shares its Mat
    broken.motion.at<double>(2, 4) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(formatBvh(broken), cv::Exception);
    broken = clip;
    std::swap(broken.joints[1], broken.joints[2]);
    EXPECT_THROW(formatBvh(broken), cv::Exception);
    broken = clip;
    broken.joints[3].name = "two words";
    EXPECT_THROW(formatBvh(broken), cv::Exception);

    const std::string dir = tempDir("bvh_export");
    EXPECT_THROW(writeBvh(dir + "/missing/p7.bvh", clip), cv::Exception);
    writeFile(dir + "/p7.bvh", "older");
    EXPECT_THROW(writeBvh(dir + "/p7.bvh", broken), cv::Exception);
    EXPECT_EQ(readFile(dir + "/p7.bvh"), "older");
    writeBvh(dir + "/p7.bvh", clip);
    EXPECT_EQ(readBvh(dir + "/p7.bvh").frameCount(), 5);
    EXPECT_EQ(listDir(dir), std::vector<std::string>{"p7.bvh"});  // no temporary left beside it
}

// doc/bvh.md, "Blender": Blender's BVH importer reads the file and shows the same motion. Runs where Blender is
// installed (not a dependency of the build: `apt-get install blender`), with the script doc/bvh.md describes.
TEST(Sportpose_BvhExport, blenderImportsTheSameMotion)
{
    if (runCommand("command -v blender").exit_code != 0)
        GTEST_SKIP() << "blender is not installed";
    std::mt19937 rng(11);
    const BodyDimensions body(1.7);
    const std::vector<BodyPose> poses = randomPoses(rng, 40);
    const std::string dir = tempDir("bvh_blender"), path = dir + "/p1.bvh";
    writeBvh(path, bvhFromPoses(body, poses, 1.0 / 30, "p1"));
    const std::string script = testDataDir() + "/../../doc/blender/import_bvh.py";
    const std::vector<int> frames = {1, 17, 40};  // Blender's frames: BVH frame 0 is Blender's 1
    const auto python = [](const std::string& text) {  // a Python string literal
        std::string q = "'";
        for (char c : text)
            q += (c == '\\' || c == '\'') ? std::string("\\") + c : std::string(1, c);
        return q + "'";
    };
    std::string expr = "import sys; sys.argv = ['', " + python(path);
    for (int f : frames)
        expr += ", '" + std::to_string(f) + "'";
    expr += "]; exec(open(" + python(script) + ").read())";
    const CliRun r = runCommand("blender -b --factory-startup --python-exit-code 1 --python-expr " + shellQuote(expr));
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

    std::istringstream lines(r.out);
    std::string line;
    std::map<std::pair<int, std::string>, Vec3d> heads;
    bool range_seen = false;
    while (std::getline(lines, line))
    {
        std::istringstream words(line);
        std::string tag, kind;
        if (!(words >> tag >> kind) || tag != "SPORTPOSE")
            continue;
        if (kind == "range")
        {
            double first = 0, last = 0, fps = 0;
            std::string fps_word;
            words >> first >> last >> fps_word >> fps;
            EXPECT_EQ(first, 1);
            EXPECT_EQ(last, 40);
            EXPECT_NEAR(fps, 30.0, 1e-6);
            range_seen = true;
        }
        else if (kind == "joint")
        {
            int frame = 0;
            std::string name;
            Vec3d p;
            words >> frame >> name >> p[0] >> p[1] >> p[2];
            heads[{frame, name}] = p;
        }
    }
    EXPECT_TRUE(range_seen) << r.out;
    // Blender's point is 100 * the world point (centimetres, Z up); bone heads are the joints.
    double worst = 0;
    for (int f : frames)
    {
        const BodyKinematics truth = forwardKinematics(body, poses[f - 1]);
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            const auto it = heads.find({f, jointName(j)});
            ASSERT_TRUE(it != heads.end()) << "Blender frame " << f << " has no bone " << jointName(j);
            worst = std::max(worst, norm(it->second * 0.01 - truth.positions[j]));
        }
    }
    std::cout << "[ BVH      ] Blender's bone heads within " << worst * 1e3 << " mm of the model's joints\n";
    EXPECT_LT(worst, 1e-4);
}

}  // namespace
