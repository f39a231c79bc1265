// This file is part of sportpose. COCO-17 key-points in (see detections.hpp).
#include <map>

#include "detections.hpp"
#include "detection_files.hpp"

namespace sportpose_cli {

namespace {

// The frame of each image id, from the file names of the `images` list.
std::map<std::string, long long> imageFrames(const JsonField& images)
{
    std::map<std::string, long long> frames;
    for (size_t i = 0, n = images.arraySize(); i < n; ++i)
    {
        const JsonField image = images.at(i);
        image.object();
        const std::string name = image["file_name"].string();
        const long long frame = frameNumberOfName(name);
        if (frame < 0)
            image["file_name"].fail("\"" + name + "\" does not end in a frame number");
        if (!frames.emplace(idText(image["id"]), frame).second)
            image["id"].fail("image id " + idText(image["id"]) + " is given twice");
    }
    return frames;
}

}  // namespace

std::vector<Detection> readCocoDetections(const std::string& path, const FrameNumbering& numbering,
                                          double min_score, cv::Size image_size)
{
    const nlohmann::json root = readJsonFile(path);
    const JsonField top(&root, "", path);
    JsonField results = top;
    std::map<std::string, long long> frames;
    const bool named = top.isObject();
    if (named)
    {
        if (!top["annotations"].exists())
            top.fail("expected a list of results ([{\"image_id\", \"keypoints\", ...}]) or a COCO file with "
                     "\"images\" and \"annotations\"");
        results = top["annotations"];
        frames = imageFrames(top["images"]);
    }
    else if (!top.isArray())
        top.fail("expected a list of results ([{\"image_id\", \"keypoints\", ...}]) or a COCO file with "
                 "\"images\" and \"annotations\"");

    std::vector<Detection> out;
    for (size_t i = 0, n = results.arraySize(); i < n; ++i)
    {
        const JsonField r = results.at(i);
        r.object();
        if (r["category_id"].exists() && r["category_id"].integer(0, 1e9) != 1)
            continue;  // not a person
        const JsonField id = r["image_id"];
        long long frame = -1;
        if (named)
        {
            const auto it = frames.find(idText(id));
            if (it == frames.end())
                id.fail("image id " + idText(id) + " is not in \"images\"");
            frame = it->second;
        }
        else if (id.exists() && id.value().is_string())
        {
            frame = frameNumberOfName(id.string());
            if (frame < 0)
                id.fail("\"" + id.string() + "\" is neither a frame number nor a file name ending in one");
        }
        else
            frame = id.integer(0, 1e12);
        const std::vector<double> k = r["keypoints"].numbers(51, "17 key-points: x, y, score");
        DetectorPoints points;  // COCO's order is DetectorPoints' first 17
        for (int j = 0; j < 17; ++j)
        {
            points.p[j] = cv::Point2d(k[3 * j], k[3 * j + 1]);
            points.score[j] = k[3 * j + 2];
        }
        Detection d;
        d.frame = offsetFrame(id, frame, numbering);
        if (r["track_id"].exists())
            d.track = idText(r["track_id"]);
        d.where = path + ": [" + std::to_string(i) + "]";
        mapToFeatures(points, min_score, image_size, d);
        out.push_back(d);
    }
    return out;
}

}  // namespace sportpose_cli
