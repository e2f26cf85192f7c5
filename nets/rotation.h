// The rotations of the networks' inputs and outputs, with plain types for tests and tools
// (the networks use the tensor forms in rotation_impl.h).
//
// Convention: images are row-major with row following x and column following y. Rotating by
// phi samples the input at R(phi) p for each output location p, in normalised coordinates
// (x = column, y = row, centre 0): the content turns by -phi. The GPN's orientation a uses
// phi = pi/2 - 2 pi a / 16, which turns the closing axis onto +column; a push of direction
// angle (atan2(dy, dx)) uses phi = pi/2 - angle, which turns its motion onto +column (the
// "+x of the image" of the paper).
#pragma once

#include <cstdint>

#include <vector>

namespace nets {

/// The rotation angle that turns a direction (atan2 of (d col, d row)) onto +column.
double rotationToColumns(double direction);

/// Where pixel (row, col) of a size x size image lands after rotating by phi.
void rotatedPixel(double row, double col, int size, double phi, double& out_row, double& out_col);

/// Where a w x w window of a big x big frame starts along one axis: a multiple of 32 (the
/// networks' total stride, so the window's features line up with the whole frame's) such that
/// [need0, need1] lies inside it, except beyond the frame's edges (which both see as zeros), as
/// centred on `mid` as the alignment allows; -1 if none does.
int64_t alignedWindowStart(double need0, double need1, double mid, int64_t w, int64_t big);

/// Rotates a single-channel size x size image (bilinear, or nearest for masks; zeros outside).
std::vector<float> rotateImage(const std::vector<float>& img, int size, double phi, bool nearest);

}  // namespace nets
