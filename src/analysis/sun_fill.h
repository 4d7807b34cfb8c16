// The sun's region as a flood fill from a seed (sun.cpp for a click or an 8-bit photo's
// candidate, sun_radiance.cpp for an HDR photo's peak).
#pragma once

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace sunshift::analysis {

/// The 8-connected pixels reached from (sx, sy) through pixels where keep(x, y) holds, within
/// max_r pixels of the seed; then a morphological closing of radius 2 and a hole fill (the
/// background not reachable from the mask's bounding-box border), since JPEG ringing leaves
/// pinholes and a ragged rim in a clipped disc. Returns the w x h 0/255 mask; `box` is its
/// bounding box.
template <class Keep>
cv::Mat fill_region(int w, int h, int sx, int sy, double max_r, Keep keep, cv::Rect& box) {
    cv::Mat m(h, w, CV_8U, cv::Scalar(0));
    std::vector<std::pair<int, int>> stack{{sx, sy}};
    m.at<std::uint8_t>(sy, sx) = 255;
    while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                std::uint8_t& v = m.at<std::uint8_t>(ny, nx);
                if (v || std::hypot(double(nx - sx), double(ny - sy)) > max_r || !keep(nx, ny)) continue;
                v = 255;
                stack.emplace_back(nx, ny);
            }
    }
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
    cv::morphologyEx(m, m, cv::MORPH_CLOSE, k);
    box = cv::boundingRect(m);
    cv::Mat sub = m(box).clone();
    cv::Mat padded;
    cv::copyMakeBorder(sub, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(128));
    for (int y = 0; y < sub.rows; ++y)
        for (int x = 0; x < sub.cols; ++x)
            if (padded.at<std::uint8_t>(y + 1, x + 1) == 0) sub.at<std::uint8_t>(y, x) = 255;
    sub.copyTo(m(box));
    return m;
}

}  // namespace sunshift::analysis
