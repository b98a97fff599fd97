#pragma once
// SemanticDescription: what a URDF does not say, read from an SRDF-style file:
// disabled collision pairs, sole rectangles (support polygon), named chains (groups).
//
//   <robot name="nao">
//     <group name="right_arm"><chain base_link="torso" tip_link="r_gripper"/></group>
//     <disable_collisions link1="torso" link2="Neck" reason="Adjacent"/>
//     <sole link="l_sole" min_x="-0.03" max_x="0.07" min_y="-0.02" max_y="0.03"/>
//   </robot>
#include <string>
#include <vector>

namespace mobimo::core {

struct DisabledCollision {
  std::string link1, link2, reason;
};

/// Contact rectangle of a sole in the sole frame (sole plane z = 0) [m].
struct SoleRectangle {
  std::string link;
  double min_x = 0, max_x = 0, min_y = 0, max_y = 0;
};

struct ChainGroup {
  std::string name, base_link, tip_link;
};

struct SemanticDescription {
  std::string robot_name;
  std::vector<DisabledCollision> disabled_collisions;
  std::vector<SoleRectangle> soles;
  std::vector<ChainGroup> groups;
};

/// Read an SRDF file. Throws ModelError naming the file (and line) on bad input.
SemanticDescription loadSemanticDescription(const std::string& path);
/// Parse SRDF text; `source` names it in messages.
SemanticDescription parseSemanticDescription(const std::string& text,
                                             const std::string& source = "<string>");
/// The SRDF beside a URDF: same path with the extension .srdf; empty description when absent.
SemanticDescription loadSemanticDescriptionFor(const std::string& urdf_path);

}  // namespace mobimo::core
