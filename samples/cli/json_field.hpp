// This file is part of sportpose. Reading someone else's JSON file field by field: every error names the file
// and the field as a path (`[3].keypoints`, `people[0].pose_keypoints_2d`), as the scene reader's do.
#ifndef SPORTPOSE_CLI_JSON_FIELD_HPP
#define SPORTPOSE_CLI_JSON_FIELD_HPP

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"

namespace sportpose_cli {

/** A field of a parsed JSON file, or a missing one. The file's tree and name must outlive it. Errors are
CliError (exit 2) reading `<file>: <path>: <problem>`. */
class JsonField
{
public:
    JsonField(const nlohmann::json* value, std::string path, const std::string& file)
        : v_(value), path_(std::move(path)), file_(&file)
    {
    }

    [[noreturn]] void fail(const std::string& problem) const
    {
        throw CliError(*file_ + ": " + (path_.empty() ? std::string("top level") : path_) + ": " + problem);
    }

    bool exists() const { return v_ != nullptr && !v_->is_null(); }
    const nlohmann::json& value() const { return *v_; }
    const std::string& path() const { return path_; }
    bool isArray() const { return exists() && v_->is_array(); }
    bool isObject() const { return exists() && v_->is_object(); }

    JsonField operator[](const std::string& key) const
    {
        const std::string p = path_.empty() ? key : path_ + "." + key;
        if (!v_ || !v_->is_object())
            return JsonField(nullptr, p, *file_);
        const auto it = v_->find(key);
        return JsonField(it == v_->end() ? nullptr : &*it, p, *file_);
    }
    JsonField at(size_t i) const { return JsonField(&(*v_)[i], path_ + "[" + std::to_string(i) + "]", *file_); }

    const nlohmann::json& object() const
    {
        required();
        if (!v_->is_object())
            fail(std::string("must be an object, not ") + v_->type_name());
        return *v_;
    }
    size_t arraySize() const
    {
        required();
        if (!v_->is_array())
            fail(std::string("must be an array, not ") + v_->type_name());
        return v_->size();
    }
    double number() const
    {
        required();
        if (!v_->is_number())
            fail(std::string("must be a number, not ") + v_->type_name());
        const double x = v_->get<double>();
        if (!std::isfinite(x))
            fail("must be a finite number");
        return x;
    }
    //! A whole number in [lo, hi].
    long long integer(double lo, double hi) const
    {
        const double x = number();
        if (x != std::floor(x))
            fail("must be a whole number, got " + std::to_string(x));
        if (x < lo || x > hi)
            fail("must be between " + std::to_string((long long)lo) + " and " + std::to_string((long long)hi) +
                 ", got " + std::to_string((long long)x));
        return (long long)x;
    }
    std::string string() const
    {
        required();
        if (!v_->is_string())
            fail(std::string("must be a string, not ") + v_->type_name());
        return v_->get<std::string>();
    }
    //! An array of exactly @p n finite numbers; @p what says what they are, for the message.
    std::vector<double> numbers(size_t n, const std::string& what) const
    {
        if (arraySize() != n)
            fail("must hold " + std::to_string(n) + " numbers (" + what + "), got " + std::to_string(v_->size()));
        std::vector<double> out;
        for (size_t i = 0; i < n; ++i)
            out.push_back(at(i).number());
        return out;
    }

private:
    void required() const
    {
        if (!exists())
            fail("is required");
    }

    const nlohmann::json* v_;
    std::string path_;
    const std::string* file_;
};

//! Parses the JSON file @p path; a file that cannot be read or is not JSON is a CliError naming it.
nlohmann::json readJsonFile(const std::string& path);

/** The frame number a file name ends in: the last run of digits in its name, without the folder, the
extension and OpenPose's `_keypoints` suffix (`clip_000000000012_keypoints.json` -> 12, `frame_0007.jpg` -> 7);
-1 when it holds no digits. */
long long frameNumberOfName(const std::string& name);

}  // namespace sportpose_cli

#endif
