#pragma once
// Graph-based visual saliency (Harel, Koch and Perona 2006, GBVS), the detector of
// 002_cc4ba08b552528cf.txt 4.1.2, at one coarse scale: feature maps (intensity and four Gabor
// orientation energies) on a coarse grid; activation = equilibrium distribution of a Markov chain
// whose edge weights are feature dissimilarity |log(M(i)/M(j))| times a Gaussian of grid distance;
// normalisation = a second chain weighted by the activation; maps summed and upsampled.
// Simplifications against the paper's GBVS: one scale (not three), no colour channels.
#include <opencv2/core.hpp>
#include <string>

namespace rovernav::roi {

struct SaliencyOptions {
  int grid_cols = 32;            // coarse map size (the graph has grid_cols x grid_rows nodes)
  double sigma_fraction = 0.15;  // Gaussian of distance: sigma = this x the grid's width
  int iterations = 60;           // power iterations per Markov chain
  double n_sigma = 2.0;          // salient = saliency above mean + n sigma

  std::string Validate() const;
};

// Saliency in [0, 1], CV_32F, the input's size.
cv::Mat GraphSaliency(const cv::Mat& grey8, const SaliencyOptions& options);
// 255 where GraphSaliency is above mean + n_sigma sigma.
cv::Mat SalientMask(const cv::Mat& grey8, const SaliencyOptions& options);

}  // namespace rovernav::roi
