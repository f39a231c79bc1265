// This file is part of sportpose. Reading someone else's JSON file (see json_field.hpp).
#include "json_field.hpp"

#include <cctype>
#include <fstream>
#include <sstream>

namespace sportpose_cli {

nlohmann::json readJsonFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw CliError(path + ": cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
        throw CliError(path + ": cannot read");
    try
    {
        return nlohmann::json::parse(text.str());
    }
    catch (const nlohmann::json::exception& e)
    {
        throw CliError(path + ": not JSON: " + e.what());
    }
}

long long frameNumberOfName(const std::string& name)
{
    std::string base = name.substr(name.find_last_of('/') + 1);
    const std::string suffix = "_keypoints.json";
    if (base.size() > suffix.size() && base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0)
        base.erase(base.size() - suffix.size());
    else if (base.find('.') != std::string::npos)
        base.erase(base.find_last_of('.'));
    size_t end = base.size();
    while (end > 0 && !std::isdigit((unsigned char)base[end - 1]))
        --end;
    size_t begin = end;
    while (begin > 0 && std::isdigit((unsigned char)base[begin - 1]))
        --begin;
    if (begin == end || end - begin > 12)
        return -1;
    return std::stoll(base.substr(begin, end - begin));
}

}  // namespace sportpose_cli
