// This file is part of sportpose. Test helper: reading, writing and listing files, and scratch folders that
// are removed (with what is in them) when the test program ends.
#ifndef SPORTPOSE_TEST_FILES_HPP
#define SPORTPOSE_TEST_FILES_HPP

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace sportpose_test {

inline std::string readFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

inline void writeFile(const std::string& path, const std::string& text)
{
    std::ofstream(path, std::ios::binary) << text;
}

inline bool exists(const std::string& path)
{
    struct stat st;
    return ::stat(path.c_str(), &st) == 0;
}

//! The names in a folder, sorted, without "." and "..".
inline std::vector<std::string> listDir(const std::string& dir)
{
    std::vector<std::string> names;
    if (DIR* d = ::opendir(dir.c_str()))
    {
        while (dirent* e = ::readdir(d))
            if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
                names.push_back(e->d_name);
        ::closedir(d);
    }
    std::sort(names.begin(), names.end());
    return names;
}

//! A fresh folder under the test temporary folder, named after @p tag; removed when the program ends.
inline std::string tempDir(const std::string& tag)
{
    struct Folders
    {
        std::vector<std::string> dirs;
        ~Folders()
        {
            for (const std::string& dir : dirs)
            {
                for (const std::string& name : listDir(dir))
                    std::remove((dir + "/" + name).c_str());
                ::rmdir(dir.c_str());
            }
        }
    };
    static Folders folders;
    const std::string dir = ::testing::TempDir() + "sportpose_" + tag + "_" + std::to_string(::getpid()) + "_" +
                            std::to_string(folders.dirs.size());
    ::mkdir(dir.c_str(), 0700);
    folders.dirs.push_back(dir);
    return dir;
}

}  // namespace sportpose_test

#endif
