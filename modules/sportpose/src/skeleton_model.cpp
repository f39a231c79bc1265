// This file is part of sportpose, a module in the style of OpenCV contrib.
// The body model: joint names and hierarchy, body dimensions, poses and forward kinematics.
#include "precomp.hpp"

#include "opencv2/sportpose/body_model.hpp"
#include "skeleton_internal.hpp"

namespace cv {
namespace sportpose {

namespace {

const char* const kJointNames[JOINT_COUNT] = {
    "pelvis", "lumbar", "thoracic", "neck", "head",
    "l_clavicle", "l_shoulder", "l_elbow", "l_wrist",
    "r_clavicle", "r_shoulder", "r_elbow", "r_wrist",
    "l_hip", "l_knee", "l_ankle", "r_hip", "r_knee", "r_ankle"};

const char* const kFeatureNames[FEATURE_COUNT] = {
    "pelvis", "head", "l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle",
    "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"};

const int kFeatureJoint[FEATURE_COUNT] = {
    JOINT_PELVIS, JOINT_HEAD, JOINT_L_HIP, JOINT_R_HIP, JOINT_L_KNEE, JOINT_R_KNEE, JOINT_L_ANKLE, JOINT_R_ANKLE,
    JOINT_L_SHOULDER, JOINT_R_SHOULDER, JOINT_L_ELBOW, JOINT_R_ELBOW, JOINT_L_WRIST, JOINT_R_WRIST};

// Segment table: name, member and the ratio to the stature. The longitudinal limb ratios, ankle height, foot
// length and the shoulder breadth (sc_width + 2 clavicle = 0.259) are Drillis & Contini's as tabulated by Winter
// (2009, Fig. 4.1); the trunk is split between the hip-joint height 0.530 and the head centre 0.936 (eye height)
// with the shoulder height 0.818, and the hip joint separation (0.104) follows Bell et al.'s 72 % of an ASIS
// breadth of 0.145 H. doc/skeleton.md gives the same table.
struct SegmentEntry
{
    const char* name;
    double BodyDimensions::*member;
    double ratio;
};
const SegmentEntry kSegments[] = {
    {"pelvis_width", &BodyDimensions::pelvis_width, 0.104},
    {"sacrum", &BodyDimensions::sacrum, 0.040},
    {"lumbar", &BodyDimensions::lumbar, 0.100},
    {"thoracic", &BodyDimensions::thoracic, 0.160},
    {"neck", &BodyDimensions::neck, 0.045},
    {"head", &BodyDimensions::head, 0.061},
    {"sternum", &BodyDimensions::sternum, 0.148},
    {"sc_width", &BodyDimensions::sc_width, 0.025},
    {"clavicle", &BodyDimensions::clavicle, 0.117},
    {"upper_arm", &BodyDimensions::upper_arm, 0.186},
    {"forearm", &BodyDimensions::forearm, 0.146},
    {"hand", &BodyDimensions::hand, 0.108},
    {"thigh", &BodyDimensions::thigh, 0.245},
    {"shank", &BodyDimensions::shank, 0.246},
    {"ankle_height", &BodyDimensions::ankle_height, 0.039},
    {"foot_length", &BodyDimensions::foot_length, 0.117},
    {"heel", &BodyDimensions::heel, 0.035},
};
const int kSegmentCount = (int)(sizeof(kSegments) / sizeof(kSegments[0]));
// The head's upper half above its centre, as a multiple of the head segment (0.064 H / 0.061 H).
const double kHeadTopRatio = 0.064 / 0.061;

void checkLength(const char* name, double value)
{
    if (!std::isfinite(value) || !(value > 0))
        CV_Error_(Error::StsBadArg, ("body dimensions: segment '%s' must be finite and > 0 (got %g)", name, value));
}

int checkedJoint(int joint, const char* what)
{
    if (joint < 0 || joint >= JOINT_COUNT)
        CV_Error_(Error::StsOutOfRange, ("%s: joint index %d is outside [0, %d)", what, joint, (int)JOINT_COUNT));
    return joint;
}

}  // namespace

String jointName(int joint)
{
    return kJointNames[checkedJoint(joint, "jointName")];
}

int jointIndex(const String& name)
{
    for (int j = 0; j < JOINT_COUNT; ++j)
        if (name == kJointNames[j])
            return j;
    return -1;
}

int jointParent(int joint)
{
    return detail::kJointParent[checkedJoint(joint, "jointParent")];
}

String posingFeatureName(int feature)
{
    CV_CheckGE(feature, 0, "posingFeatureName: feature index must be >= 0");
    CV_CheckLT(feature, (int)FEATURE_COUNT, "posingFeatureName: feature index must be < 14");
    return kFeatureNames[feature];
}

int posingFeatureIndex(const String& name)
{
    for (int f = 0; f < FEATURE_COUNT; ++f)
        if (name == kFeatureNames[f])
            return f;
    return -1;
}

int posingFeatureJoint(int feature)
{
    CV_CheckGE(feature, 0, "posingFeatureJoint: feature index must be >= 0");
    CV_CheckLT(feature, (int)FEATURE_COUNT, "posingFeatureJoint: feature index must be < 14");
    return kFeatureJoint[feature];
}

// ---------------------------------------------------------------------------------------------- BodyDimensions

BodyDimensions::BodyDimensions(double stature)
{
    if (!std::isfinite(stature) || !(stature > 0))
        CV_Error_(Error::StsBadArg, ("BodyDimensions: the stature must be finite and > 0 (got %g m)", stature));
    for (const SegmentEntry& s : kSegments)
        this->*s.member = s.ratio * stature;
}

double BodyDimensions::stature() const
{
    return ankle_height + shank + thigh + sacrum + lumbar + thoracic + neck + head + headTop();
}

double BodyDimensions::headTop() const
{
    return head * kHeadTopRatio;
}

std::vector<String> BodyDimensions::segmentNames()
{
    std::vector<String> names;
    for (const SegmentEntry& s : kSegments)
        names.push_back(s.name);
    return names;
}

std::vector<double> BodyDimensions::toVector() const
{
    std::vector<double> v;
    for (const SegmentEntry& s : kSegments)
        v.push_back(this->*s.member);
    return v;
}

BodyDimensions BodyDimensions::fromVector(const std::vector<double>& lengths)
{
    CV_CheckEQ((int)lengths.size(), kSegmentCount, "BodyDimensions::fromVector: one length per segment name");
    BodyDimensions body;
    for (int i = 0; i < kSegmentCount; ++i)
    {
        checkLength(kSegments[i].name, lengths[i]);
        body.*kSegments[i].member = lengths[i];
    }
    return body;
}

double BodyDimensions::length(const String& name) const
{
    for (const SegmentEntry& s : kSegments)
        if (name == s.name)
            return this->*s.member;
    CV_Error_(Error::StsBadArg, ("BodyDimensions: unknown segment '%s'", name.c_str()));
}

void BodyDimensions::setLength(const String& name, double value)
{
    for (const SegmentEntry& s : kSegments)
        if (name == s.name)
        {
            checkLength(s.name, value);
            this->*s.member = value;
            return;
        }
    CV_Error_(Error::StsBadArg, ("BodyDimensions: unknown segment '%s'", name.c_str()));
}

void BodyDimensions::write(FileStorage& fs) const
{
    for (const SegmentEntry& s : kSegments)
        fs << s.name << this->*s.member;
}

void BodyDimensions::read(const FileNode& node)
{
    if (!node.isMap())
        CV_Error(Error::StsBadArg, "body dimensions: expected a map of segment lengths");
    BodyDimensions body;
    for (const SegmentEntry& s : kSegments)
    {
        const FileNode n = node[s.name];
        if (n.empty() || !(n.isReal() || n.isInt()))
            CV_Error_(Error::StsBadArg, ("body dimensions: segment '%s' is missing or not a number", s.name));
        const double value = n.isInt() ? (double)(int)n : (double)n;
        checkLength(s.name, value);
        body.*s.member = value;
    }
    *this = body;
}

void write(FileStorage& fs, const String& name, const BodyDimensions& body)
{
    fs << name << "{";
    body.write(fs);
    fs << "}";
}

void read(const FileNode& node, BodyDimensions& body, const BodyDimensions& default_value)
{
    if (node.empty())
        body = default_value;
    else
        body.read(node);
}

// ---------------------------------------------------------------------------------------------------- BodyPose

BodyPose::BodyPose() : rotations(JOINT_COUNT, Vec4d(1, 0, 0, 0)) {}

BodyPose BodyPose::rest(const BodyDimensions& body)
{
    BodyPose pose;
    pose.root_position = Vec3d(0, 0, body.ankle_height + body.shank + body.thigh);
    return pose;
}

Vec4d BodyPose::rootOrientation() const
{
    return rotation(JOINT_PELVIS);
}

void BodyPose::setRootOrientation(const Vec4d& q)
{
    setRotation(JOINT_PELVIS, q);
}

Vec4d BodyPose::rotation(int joint) const
{
    checkedJoint(joint, "BodyPose::rotation");
    if (rotations.empty())
        return Vec4d(1, 0, 0, 0);
    CV_CheckEQ((int)rotations.size(), (int)JOINT_COUNT, "BodyPose: rotations must hold one quaternion per joint");
    return rotations[joint];
}

void BodyPose::setRotation(int joint, const Vec4d& q)
{
    checkedJoint(joint, "BodyPose::setRotation");
    const double n = norm(q);
    if (!std::isfinite(n) || !(n > 0))
        CV_Error_(Error::StsBadArg, ("BodyPose::setRotation: the quaternion of joint '%s' is zero or not finite",
                                     kJointNames[joint]));
    if (rotations.empty())
        rotations.assign(JOINT_COUNT, Vec4d(1, 0, 0, 0));
    rotations[joint] = q * (1.0 / n);
}

void BodyPose::write(FileStorage& fs) const
{
    fs << "root_position" << root_position << "rotations" << "{";
    for (int j = 0; j < JOINT_COUNT; ++j)
        fs << kJointNames[j] << rotation(j);
    fs << "}";
}

void BodyPose::read(const FileNode& node)
{
    if (!node.isMap())
        CV_Error(Error::StsBadArg, "body pose: expected a map with root_position and rotations");
    BodyPose pose;
    const FileNode p = node["root_position"];
    if (p.empty() || !p.isSeq() || p.size() != 3)
        CV_Error(Error::StsBadArg, "body pose: root_position must be a sequence of 3 numbers");
    for (int i = 0; i < 3; ++i)
        pose.root_position[i] = (double)p[i];
    const FileNode r = node["rotations"];
    if (!r.empty())
    {
        if (!r.isMap())
            CV_Error(Error::StsBadArg, "body pose: rotations must be a map from joint name to [w, x, y, z]");
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            const FileNode q = r[kJointNames[j]];
            if (q.empty())
                continue;
            if (!q.isSeq() || q.size() != 4)
                CV_Error_(Error::StsBadArg, ("body pose: rotation of '%s' must be [w, x, y, z]", kJointNames[j]));
            pose.setRotation(j, Vec4d((double)q[0], (double)q[1], (double)q[2], (double)q[3]));
        }
    }
    if (!std::isfinite(norm(pose.root_position)))
        CV_Error(Error::StsBadArg, "body pose: root_position is not finite");
    *this = pose;
}

void write(FileStorage& fs, const String& name, const BodyPose& pose)
{
    fs << name << "{";
    pose.write(fs);
    fs << "}";
}

void read(const FileNode& node, BodyPose& pose, const BodyPose& default_value)
{
    if (node.empty())
        pose = default_value;
    else
        pose.read(node);
}

// ------------------------------------------------------------------------------------------ forward kinematics

Vec3d jointRestOffset(const BodyDimensions& body, int joint)
{
    checkedJoint(joint, "jointRestOffset");
    return detail::fromVec(detail::BodyTable(body).offset[joint]);
}

Vec3d endSiteOffset(const BodyDimensions& body, int joint)
{
    checkedJoint(joint, "endSiteOffset");
    return detail::fromVec(detail::BodyTable(body).end_site[joint]);
}

BodyKinematics forwardKinematics(const BodyDimensions& body, const BodyPose& pose)
{
    const detail::BodyTable table(body);
    const detail::PoseQ q = detail::toPoseQ(pose);
    detail::Kin kin;
    detail::forward(table, q, kin);
    BodyKinematics out;
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        out.positions.push_back(detail::fromVec(kin.p[j]));
        out.orientations.push_back(detail::fromQuat(detail::Quat(kin.R[j]).normalized()));
        out.floor_points.push_back(out.positions.back());
        if (!table.end_site[j].isZero())
            out.floor_points.push_back(detail::fromVec(kin.p[j] + kin.R[j] * table.end_site[j]));
    }
    out.floor_points.push_back(detail::fromVec(kin.p[JOINT_L_ANKLE] + kin.R[JOINT_L_ANKLE] * table.l_heel));
    out.floor_points.push_back(detail::fromVec(kin.p[JOINT_R_ANKLE] + kin.R[JOINT_R_ANKLE] * table.r_heel));
    for (int f = 0; f < FEATURE_COUNT; ++f)
        out.features.push_back(detail::fromVec(detail::featurePosition(table, kin, f)));
    return out;
}

std::vector<Vec3d> posingFeatures(const BodyDimensions& body, const BodyPose& pose)
{
    return forwardKinematics(body, pose).features;
}

std::vector<Vec3d> restPelvisFrameFeatures(const BodyDimensions& body)
{
    BodyPose pose;
    pose.root_position = Vec3d(0, 0, 0);
    return posingFeatures(body, pose);
}

namespace detail {

const std::array<int, JOINT_COUNT> kJointParent = {
    -1, JOINT_PELVIS, JOINT_LUMBAR, JOINT_THORACIC, JOINT_NECK,
    JOINT_THORACIC, JOINT_L_CLAVICLE, JOINT_L_SHOULDER, JOINT_L_ELBOW,
    JOINT_THORACIC, JOINT_R_CLAVICLE, JOINT_R_SHOULDER, JOINT_R_ELBOW,
    JOINT_PELVIS, JOINT_L_HIP, JOINT_L_KNEE, JOINT_PELVIS, JOINT_R_HIP, JOINT_R_KNEE};

const std::array<LimbChain, 4> kLimbs = {{
    {JOINT_L_HIP, JOINT_L_KNEE, JOINT_L_ANKLE, FEATURE_L_HIP, FEATURE_L_KNEE, FEATURE_L_ANKLE},
    {JOINT_L_SHOULDER, JOINT_L_ELBOW, JOINT_L_WRIST, FEATURE_L_SHOULDER, FEATURE_L_ELBOW, FEATURE_L_WRIST},
    {JOINT_R_HIP, JOINT_R_KNEE, JOINT_R_ANKLE, FEATURE_R_HIP, FEATURE_R_KNEE, FEATURE_R_ANKLE},
    {JOINT_R_SHOULDER, JOINT_R_ELBOW, JOINT_R_WRIST, FEATURE_R_SHOULDER, FEATURE_R_ELBOW, FEATURE_R_WRIST},
}};

BodyTable::BodyTable(const BodyDimensions& b)
{
    for (const SegmentEntry& s : kSegments)
        checkLength(s.name, b.*s.member);
    offset.fill(Vec3::Zero());
    end_site.fill(Vec3::Zero());
    // The pelvis frame: X to the player's right, Y forwards, Z up; left joints sit at negative X.
    offset[JOINT_LUMBAR] = Vec3(0, 0, b.sacrum);
    offset[JOINT_THORACIC] = Vec3(0, 0, b.lumbar);
    offset[JOINT_NECK] = Vec3(0, 0, b.thoracic);
    offset[JOINT_HEAD] = Vec3(0, 0, b.neck);
    end_site[JOINT_HEAD] = Vec3(0, 0, b.head);
    for (int side = 0; side < 2; ++side)
    {
        const double sx = side == 0 ? -1.0 : 1.0;
        const int clav = side == 0 ? JOINT_L_CLAVICLE : JOINT_R_CLAVICLE;
        offset[clav] = Vec3(sx * 0.5 * b.sc_width, 0, b.sternum);
        offset[clav + 1] = Vec3(sx * b.clavicle, 0, 0);      // shoulder
        offset[clav + 2] = Vec3(0, 0, -b.upper_arm);         // elbow
        offset[clav + 3] = Vec3(0, 0, -b.forearm);           // wrist
        end_site[clav + 3] = Vec3(0, 0, -b.hand);            // hand tip
        const int hip = side == 0 ? JOINT_L_HIP : JOINT_R_HIP;
        offset[hip] = Vec3(sx * 0.5 * b.pelvis_width, 0, 0);
        offset[hip + 1] = Vec3(0, 0, -b.thigh);              // knee
        offset[hip + 2] = Vec3(0, 0, -b.shank);              // ankle
        end_site[hip + 2] = Vec3(0, b.foot_length, -b.ankle_height);  // toe, at the sole
    }
    l_heel = r_heel = Vec3(0, -b.heel, -b.ankle_height);
}

PoseQ toPoseQ(const BodyPose& pose)
{
    PoseQ q;
    q.root = toVec(pose.root_position);
    if (!q.root.allFinite())
        CV_Error(Error::StsBadArg, "body pose: root_position is not finite");
    if (!pose.rotations.empty())
    {
        CV_CheckEQ((int)pose.rotations.size(), (int)JOINT_COUNT,
                   "body pose: rotations must hold one quaternion per joint");
        for (int j = 0; j < JOINT_COUNT; ++j)
        {
            const Vec4d& r = pose.rotations[j];
            if (!std::isfinite(r[0] + r[1] + r[2] + r[3]))
                CV_Error_(Error::StsBadArg, ("body pose: the rotation of '%s' is not finite", kJointNames[j]));
            q.q[j] = toQuat(r);
        }
    }
    return q;
}

BodyPose fromPoseQ(const PoseQ& q)
{
    BodyPose pose;
    pose.root_position = fromVec(q.root);
    for (int j = 0; j < JOINT_COUNT; ++j)
    {
        Quat r = q.q[j].normalized();
        if (r.w() < 0)
            r.coeffs() = -r.coeffs();
        pose.rotations[j] = fromQuat(r);
    }
    return pose;
}

void forward(const BodyTable& table, const PoseQ& pose, Kin& kin)
{
    for (int j = 0; j < JOINT_COUNT; ++j)
        forwardJoint(table, pose, j, kin);
}

Vec3 featurePosition(const BodyTable& table, const Kin& kin, int feature)
{
    if (feature == FEATURE_HEAD)
        return kin.p[JOINT_HEAD] + kin.R[JOINT_HEAD] * table.end_site[JOINT_HEAD];
    return kin.p[kFeatureJoint[feature]];
}

double lowestPoint(const BodyTable& table, const Kin& kin, int first_joint, int last_joint)
{
    double z = std::numeric_limits<double>::infinity();
    for (int j = first_joint; j <= last_joint; ++j)
    {
        z = std::min(z, kin.p[j].z());
        if (!table.end_site[j].isZero())
            z = std::min(z, (kin.p[j] + kin.R[j] * table.end_site[j]).z());
        if (j == JOINT_L_ANKLE)
            z = std::min(z, (kin.p[j] + kin.R[j] * table.l_heel).z());
        if (j == JOINT_R_ANKLE)
            z = std::min(z, (kin.p[j] + kin.R[j] * table.r_heel).z());
    }
    return z;
}

}  // namespace detail

}  // namespace sportpose
}  // namespace cv
