// Joint-angle tables through CsvJointNames and ParseCsvTable, as `motionkb import x.csv` calls
// them after reading the file. The importer parses against the stored skeleton that has every
// joint the table names; here that is the embedded humanoid when it has them all, else a chain
// of the named joints (a skeleton some BVH file could have stored).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_support.h"
#include "importers/csv_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace motionkb;
  const std::string_view text = fuzz::AsText(data, size);
  auto names = CsvJointNames(text, "fuzz.csv");
  fuzz::Report("CsvJointNames", names.status());
  if (!names.ok()) return 0;
  const Skeleton& humanoid = fuzz::HumanoidSkeleton();
  bool humanoid_fits = true;
  for (const std::string& name : *names) humanoid_fits &= humanoid.FindJoint(name) >= 0;
  const Skeleton chain = humanoid_fits ? Skeleton{} : fuzz::ChainSkeleton(*names);
  const Skeleton& skeleton = humanoid_fits ? humanoid : chain;
  // No stored skeleton could have these joints.
  if (!fuzz::Report("skeleton", skeleton.Validate()).ok()) return 0;
  auto motion = ParseCsvTable(text, "fuzz.csv", skeleton);
  fuzz::Report("ParseCsvTable", motion.status());
  if (motion.ok()) fuzz::Report("Validate", motion->clip.Validate(motion->skeleton));
  return 0;
}
