// This file is part of sportpose, a module in the style of OpenCV contrib.
// Internal: reading a JSON tree field by field, every error naming the file and the field's path
// ("players[0].keyframes[2].keypoints.l_wrist"). Used by the scene and the reconstruction readers.
#ifndef OPENCV_SPORTPOSE_JSON_NODE_HPP
#define OPENCV_SPORTPOSE_JSON_NODE_HPP

#include "precomp.hpp"

#include <nlohmann/json.hpp>

namespace cv {
namespace sportpose {
namespace detail {

class JsonNode
{
public:
    //! @p value may be null (a missing field); @p file and the tree must outlive the node.
    JsonNode(const nlohmann::json* value, std::string path, const std::string& file, int error_code)
        : v_(value), path_(std::move(path)), file_(file), code_(error_code)
    {
    }

    [[noreturn]] void fail(const std::string& problem) const
    {
        CV_Error(code_, file_ + ": " + (path_.empty() ? std::string("top level") : path_) + ": " + problem);
    }

    bool exists() const { return v_ != nullptr && !v_->is_null(); }
    const std::string& path() const { return path_; }

    JsonNode operator[](const std::string& key) const
    {
        const std::string p = path_.empty() ? key : path_ + "." + key;
        if (!v_ || !v_->is_object())
            return JsonNode(nullptr, p, file_, code_);
        const auto it = v_->find(key);
        return JsonNode(it == v_->end() ? nullptr : &*it, p, file_, code_);
    }
    JsonNode at(size_t i) const { return JsonNode(&(*v_)[i], path_ + "[" + std::to_string(i) + "]", file_, code_); }

    const JsonNode& required() const
    {
        if (!exists())
            fail("is required");
        return *this;
    }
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
    double positive() const
    {
        const double x = number();
        if (!(x > 0))
            fail("must be positive, got " + format("%g", x));
        return x;
    }
    int integer(double lo = -1e9, double hi = 1e9) const
    {
        const double x = number();
        if (x != std::floor(x))
            fail("must be a whole number, got " + format("%g", x));
        if (x < lo || x > hi)
            fail(format("must be between %.0f and %.0f, got %.0f", lo, hi, x));
        return (int)x;
    }
    bool boolean() const
    {
        required();
        if (!v_->is_boolean())
            fail(std::string("must be true or false, not ") + v_->type_name());
        return v_->get<bool>();
    }
    std::string string() const
    {
        required();
        if (!v_->is_string())
            fail(std::string("must be a string, not ") + v_->type_name());
        return v_->get<std::string>();
    }
    std::vector<double> numbers(size_t n) const
    {
        if (arraySize() != n)
            fail(format("must hold %d numbers, got %d", (int)n, (int)v_->size()));
        std::vector<double> out;
        for (size_t i = 0; i < n; ++i)
            out.push_back(at(i).number());
        return out;
    }
    template <int n>
    Vec<double, n> vec() const
    {
        const std::vector<double> v = numbers(n);
        Vec<double, n> out;
        for (int i = 0; i < n; ++i)
            out[i] = v[i];
        return out;
    }
    Vec4d quaternion() const
    {
        const Vec4d q = vec<4>();
        if (std::abs(norm(q) - 1.0) > 1e-6)
            fail(format("must be a unit quaternion [w, x, y, z], its norm is %g", norm(q)));
        return q;
    }
    std::vector<int> integers() const
    {
        std::vector<int> out;
        for (size_t i = 0, n = arraySize(); i < n; ++i)
            out.push_back(at(i).integer());
        return out;
    }
    std::vector<String> strings() const
    {
        std::vector<String> out;
        for (size_t i = 0, n = arraySize(); i < n; ++i)
            out.push_back(at(i).string());
        return out;
    }

private:
    const nlohmann::json* v_;
    std::string path_;
    const std::string& file_;
    int code_;
};

}  // namespace detail
}  // namespace sportpose
}  // namespace cv

#endif
