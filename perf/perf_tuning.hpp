// This file is part of sportpose. Benchmark helper: one of a fitter's settings beyond its Params, set through its
// Algorithm::read() as a user would (the form `sportpose params` prints).
#ifndef SPORTPOSE_PERF_TUNING_HPP
#define SPORTPOSE_PERF_TUNING_HPP

#include <string>

#include <opencv2/sportpose/player_fitter.hpp>

inline cv::Ptr<cv::sportpose::PlayerFitter> withTuning(const cv::Ptr<cv::sportpose::PlayerFitter>& fitter,
                                                      const std::string& name, double value)
{
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    out << "tuning" << "{" << name << value << "}";
    cv::FileStorage in(out.releaseAndGetString(), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    fitter->read(in.root());
    return fitter;
}

#endif
