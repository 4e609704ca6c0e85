#pragma once
// `strand-studio compare A.png B.png [--mask M] [--luminance] [--json FILE]
// [--tolerance PIXEL[,AREA%]] [--diff OUT.png]`: PSNR and SSIM of image B against image A
// (core/metrics/image_metrics), and with --tolerance a regression check of B against A as its
// golden (docs/screenshot-regression.md).
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of compare for the subcommand table, and its options.
const Subcommand& compare_subcommand();
const std::vector<OptionSpec>& compare_options();
inline constexpr const char* kCompareUsage =
    "strand-studio compare A.png B.png [--mask M] [--luminance] [--json FILE] "
    "[--tolerance PIXEL[,AREA%]] [--diff OUT.png]";
inline constexpr const char* kCompareSummary =
    "PSNR and SSIM of image B against image A, optionally inside a mask";

// Runs compare on its words (without the program and subcommand names). Prints the PSNR (dB,
// "inf" for identical images) and the SSIM, with the pixels and channels compared. Returns 0 on
// success, 1 when an image cannot be read or the images cannot be compared (a one-line error
// naming the file on stderr) and 2 on usage errors. With --tolerance it returns 0 when B agrees
// with A, 1 when it differs and 2 on any error.
int run_compare(const std::vector<std::string>& args);

}  // namespace ss::cli
