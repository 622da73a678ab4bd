#include "tests/support/three_joint_bvh.h"

namespace motionkb::testing {

std::string ThreeJointBvh(int frames, const std::function<std::string(int)>& frame_values,
                          bool left_foot) {
  std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 90 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Spine\n  {\n    OFFSET 0 20 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    End Site\n    {\n      OFFSET 0 60 0\n    }\n  }\n"
      "  JOINT LeftLeg\n  {\n    OFFSET 10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n";
  if (left_foot) {
    text +=
        "    JOINT LeftFoot\n    {\n      OFFSET 0 -80 0\n      CHANNELS 0\n"
        "      End Site\n      {\n        OFFSET 0 -5 15\n      }\n    }\n";
  } else {
    text += "    End Site\n    {\n      OFFSET 0 -85 0\n    }\n";
  }
  text += "  }\n}\nMOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) text += frame_values(f) + "\n";
  return text;
}

}  // namespace motionkb::testing
