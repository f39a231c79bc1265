// This file is part of sportpose, a module in the style of OpenCV contrib.
#ifndef OPENCV_SPORTPOSE_PRECOMP_HPP
#define OPENCV_SPORTPOSE_PRECOMP_HPP

#include <opencv2/core.hpp>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "opencv2/sportpose.hpp"

#endif
