// Times CAPE (Proenca and Gao, pedropro/CAPE) on one depth PNG in millimetres, as its own
// example (run_cape_offline.cpp) does: organizing the cloud by cell, then CAPE::process, one
// thread; prints the median and the fastest of REPEAT runs. Not part of planegrip's build:
// scripts/bench-cape.sh builds it outside the repository against a CAPE checkout the user
// fetched, with OpenCV and Eigen from Debian. With --resample, it writes the depth PNG
// resampled by nearest neighbour instead (the 224 x 171 frame of the comparison).
// Usage: cape_time DEPTH.png FX FY CX CY PATCH REPEAT [CYLINDERS 0|1]
//        cape_time --resample IN.png OUT.png WIDTH HEIGHT
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/opencv.hpp>
#include <string>
#include <vector>

#include "CAPE.h"

static void organize(const Eigen::MatrixXf& in, Eigen::MatrixXf& out, const cv::Mat_<int>& map) {
  const int mxn = map.rows * map.cols, mxn2 = 2 * mxn;
  int it = 0;
  for (int r = 0; r < map.rows; r++) {
    const int* p = map.ptr<int>(r);
    for (int c = 0; c < map.cols; c++) {
      const int id = p[c];
      *(out.data() + id) = *(in.data() + it);
      *(out.data() + mxn + id) = *(in.data() + mxn + it);
      *(out.data() + mxn2 + id) = *(in.data() + mxn2 + it);
      it++;
    }
  }
}

int main(int argc, char** argv) {
  if (argc == 6 && std::string(argv[1]) == "--resample") {
    cv::Mat in = cv::imread(argv[2], cv::IMREAD_ANYDEPTH), out;
    if (in.empty()) return 1;
    cv::resize(in, out, cv::Size(atoi(argv[4]), atoi(argv[5])), 0, 0, cv::INTER_NEAREST);
    return cv::imwrite(argv[3], out) ? 0 : 1;
  }
  if (argc < 8) {
    std::fprintf(stderr, "usage: cape_time DEPTH.png FX FY CX CY PATCH REPEAT [CYLINDERS]\n");
    return 2;
  }
  cv::Mat d = cv::imread(argv[1], cv::IMREAD_ANYDEPTH);
  if (d.empty()) {
    std::fprintf(stderr, "%s: cannot read a depth PNG\n", argv[1]);
    return 1;
  }
  const float fx = atof(argv[2]), fy = atof(argv[3]), cx = atof(argv[4]), cy = atof(argv[5]);
  const int patch = atoi(argv[6]), repeat = atoi(argv[7]);
  const bool cylinders = argc > 8 && atoi(argv[8]) != 0;
  // CAPE needs whole cells: the rows and columns past the last whole cell are left out.
  const int width = d.cols / patch * patch, height = d.rows / patch * patch;
  d = d(cv::Rect(0, 0, width, height)).clone();
  d.convertTo(d, CV_32F);
  Eigen::MatrixXf cloud(width * height, 3), organized(width * height, 3);
  cloud.setZero();
  for (int r = 0; r < height; r++) {
    for (int c = 0; c < width; c++) {
      const float z = d.at<float>(r, c);
      if (z <= 0) continue;
      const int id = r * width + c;
      cloud(id, 0) = (c - cx) / fx * z;
      cloud(id, 1) = (r - cy) / fy * z;
      cloud(id, 2) = z;
    }
  }
  const int hcells = width / patch;
  cv::Mat_<int> map(height, width);
  for (int r = 0; r < height; r++) {
    for (int c = 0; c < width; c++) {
      map(r, c) =
          ((r / patch) * hcells + c / patch) * patch * patch + (r % patch) * patch + c % patch;
    }
  }
  CAPE cape(height, width, patch, patch, cylinders, std::cos(M_PI / 12), 50.0f);
  std::vector<double> times;
  int planes = 0, cyls = 0;
  for (int i = 0; i < repeat; ++i) {
    cv::Mat_<uchar> seg(height, width, uchar(0));
    std::vector<PlaneSeg> plane_params;
    std::vector<CylinderSeg> cylinder_params;
    const auto t0 = std::chrono::steady_clock::now();
    organize(cloud, organized, map);
    cape.process(organized, planes, cyls, seg, plane_params, cylinder_params);
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(times.begin(), times.end());
  std::printf("cape %d x %d patch %d: %d planes %d cylinders, median %.3f ms, min %.3f ms\n", width,
              height, patch, planes, cyls, times[times.size() / 2], times[0]);
}
