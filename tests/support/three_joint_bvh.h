#pragma once
// The small BVH body several tests write by hand, in one place; each test gives its own frames.

#include <functional>
#include <string>

namespace motionkb::testing {

// BVH text of a three-joint body in centimetres: Hips (6 channels, ZXY) 90 cm up, Spine above
// it and LeftLeg beside it (3 channels each, ZXY), every one ending in an End Site; with
// `left_foot` LeftLeg ends in a LeftFoot joint without channels instead. `frames` frames at
// 30 fps; frame f's line is `frame_values(f)` (its 12 values) and a newline.
std::string ThreeJointBvh(int frames, const std::function<std::string(int)>& frame_values,
                          bool left_foot = false);

}  // namespace motionkb::testing
