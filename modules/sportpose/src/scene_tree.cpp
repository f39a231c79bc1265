// This file is part of sportpose, a module in the style of OpenCV contrib.
#include "precomp.hpp"
#include "scene_tree.hpp"

#include <cerrno>
#include <cstdlib>

#include <yaml.h>

namespace cv {
namespace sportpose {
namespace detail {

namespace {

// Deeper nesting than any scene needs is refused before it can exhaust the stack.
const int kMaxDepth = 32;

// One open collection while the YAML events are folded into a tree.
struct YamlLevel
{
    nlohmann::json value;
    bool is_map = false;
    bool have_key = false;
    std::string key;
};

// A plain YAML scalar typed as the core schema does: null, booleans, integers, floats (with .nan and .inf),
// otherwise a string. Quoted scalars are always strings.
nlohmann::json yamlScalar(const std::string& text, bool plain)
{
    if (!plain)
        return nlohmann::json(text);
    if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL")
        return nlohmann::json();
    if (text == "true" || text == "True" || text == "TRUE")
        return nlohmann::json(true);
    if (text == "false" || text == "False" || text == "FALSE")
        return nlohmann::json(false);
    std::string lower = text;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    if (lower == ".nan")
        return nlohmann::json(std::numeric_limits<double>::quiet_NaN());
    if (lower == ".inf" || lower == "+.inf")
        return nlohmann::json(std::numeric_limits<double>::infinity());
    if (lower == "-.inf")
        return nlohmann::json(-std::numeric_limits<double>::infinity());
    // Only decimal digits, signs, a point and an exponent: strtod alone would also take "nan", "inf" and hex.
    if (text.find_first_not_of("0123456789+-.eE") != std::string::npos)
        return nlohmann::json(text);
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(begin, &end, 10);
    if (end == begin + text.size() && errno == 0)
        return nlohmann::json((int64_t)i);
    const double d = std::strtod(begin, &end);
    if (end == begin + text.size())
        return nlohmann::json(d);
    return nlohmann::json(text);
}

// libyaml's event parser (no recursion, no aliases) folded into a tree: robust on any input, unlike OpenCV
// 4.6's FileStorage, which test/fuzz_scene.cpp caught looping forever and throwing std::length_error.
nlohmann::json parseYamlTree(const std::string& text, const std::string& name)
{
    yaml_parser_t parser;
    if (!yaml_parser_initialize(&parser))
        CV_Error(Error::StsNoMem, name + ": cannot start the YAML parser");
    struct ParserGuard
    {
        yaml_parser_t* p;
        ~ParserGuard() { yaml_parser_delete(p); }
    } guard{&parser};
    yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());

    std::vector<YamlLevel> stack;
    nlohmann::json root;
    bool have_root = false, done = false;
    auto add = [&](nlohmann::json value, bool scalar, const yaml_mark_t& mark) {
        if (stack.empty())
        {
            root = std::move(value);
            have_root = true;
            return;
        }
        YamlLevel& top = stack.back();
        if (!top.is_map)
        {
            top.value.push_back(std::move(value));
            return;
        }
        if (!top.have_key)
        {
            if (!scalar)
                CV_Error_(Error::StsParseError, ("%s: not valid YAML: line %d: a key must be a plain value",
                                                 name.c_str(), (int)mark.line + 1));
            top.key = value.is_string() ? value.get<std::string>() : value.dump();
            top.have_key = true;
            return;
        }
        top.value[top.key] = std::move(value);
        top.have_key = false;
    };
    while (!done)
    {
        yaml_event_t event;
        if (!yaml_parser_parse(&parser, &event))
            CV_Error_(Error::StsParseError,
                      ("%s: not valid YAML: line %d, column %d: %s", name.c_str(), (int)parser.problem_mark.line + 1,
                       (int)parser.problem_mark.column + 1, parser.problem ? parser.problem : "syntax error"));
        struct EventGuard
        {
            yaml_event_t* e;
            ~EventGuard() { yaml_event_delete(e); }
        } event_guard{&event};
        switch (event.type)
        {
        case YAML_SEQUENCE_START_EVENT:
        case YAML_MAPPING_START_EVENT:
            if ((int)stack.size() >= kMaxDepth)
                CV_Error_(Error::StsParseError, ("%s: nested deeper than %d levels", name.c_str(), kMaxDepth));
            stack.emplace_back();
            stack.back().is_map = event.type == YAML_MAPPING_START_EVENT;
            stack.back().value = stack.back().is_map ? nlohmann::json::object() : nlohmann::json::array();
            break;
        case YAML_SEQUENCE_END_EVENT:
        case YAML_MAPPING_END_EVENT:
        {
            nlohmann::json value = std::move(stack.back().value);
            stack.pop_back();
            add(std::move(value), false, event.start_mark);
            break;
        }
        case YAML_SCALAR_EVENT:
        {
            const std::string value(reinterpret_cast<const char*>(event.data.scalar.value), event.data.scalar.length);
            add(yamlScalar(value, event.data.scalar.style == YAML_PLAIN_SCALAR_STYLE), true, event.start_mark);
            break;
        }
        case YAML_ALIAS_EVENT:
            CV_Error_(Error::StsParseError, ("%s: YAML aliases (line %d) are not supported in a scene", name.c_str(),
                                             (int)event.start_mark.line + 1));
        case YAML_DOCUMENT_END_EVENT:
        case YAML_STREAM_END_EVENT:
            done = true;  // the first document is the scene
            break;
        default:
            break;
        }
    }
    if (!have_root)
        CV_Error_(Error::StsParseError, ("%s: the YAML document is empty", name.c_str()));
    return root;
}

// Counts the nesting of brackets outside strings: nlohmann's parser keeps its own stack, but refusing absurd
// nesting up front keeps every later recursive walk bounded too.
void checkJsonDepth(const std::string& text, const std::string& name)
{
    int depth = 0;
    bool in_string = false, escaped = false;
    for (char c : text)
    {
        if (in_string)
        {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                in_string = false;
            continue;
        }
        if (c == '"')
            in_string = true;
        else if (c == '[' || c == '{')
        {
            if (++depth > kMaxDepth)
                CV_Error_(Error::StsParseError, ("%s: nested deeper than %d levels", name.c_str(), kMaxDepth));
        }
        else if (c == ']' || c == '}')
            --depth;
    }
}

}  // namespace

nlohmann::json parseSceneTree(const std::string& text, bool yaml, const std::string& name)
{
    if (!yaml)
    {
        checkJsonDepth(text, name);
        try
        {
            return nlohmann::json::parse(text);
        }
        catch (const nlohmann::json::exception& e)
        {
            // e.what() reads "[json.exception.parse_error.101] parse error at line 3, column 7: ..."
            std::string what = e.what();
            const size_t bracket = what.find("] ");
            if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
                what = what.substr(bracket + 2);
            CV_Error_(Error::StsParseError, ("%s: not valid JSON: %s", name.c_str(), what.c_str()));
        }
    }
    return parseYamlTree(text, name);
}

}  // namespace detail
}  // namespace sportpose
}  // namespace cv
