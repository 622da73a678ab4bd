#include "db/library.h"
// Library: skeleton records (one per structure), their names and joint limits.

#include <string>

#include "base/content_hash.h"
#include "base/utf8.h"
#include "motion/names.h"

namespace motionkb {

namespace {

// Hash of what must match exactly for two skeletons to share a record.
std::string StructureKey(const Skeleton& skeleton) {
  std::string text;
  for (const Joint& joint : skeleton.joints) {
    text += joint.name;
    text += '\x1f';
    text += std::to_string(joint.parent);
    text += '\x1e';
  }
  text += "end_sites:";
  for (const EndSite& site : skeleton.end_sites) {
    text += std::to_string(site.parent);
    text += ',';
  }
  return ContentHash(text);
}

}  // namespace

// ---------------------------------------------------------------- skeletons

Result<int64_t> Library::FindSkeletonLike(const Skeleton& skeleton,
                                          const std::string& structure_key) {
  auto candidates = db_.Prepare("SELECT id FROM skeletons WHERE structure_key = ? ORDER BY id");
  if (!candidates.ok()) return candidates.status();
  candidates->Bind(1, std::string_view(structure_key));
  std::vector<int64_t> ids;
  Status status;
  while (candidates->Step(&status)) ids.push_back(candidates->ColumnInt(0));
  if (!status.ok()) return status;
  for (int64_t id : ids) {
    auto stored = GetSkeleton(id);
    if (!stored.ok()) return stored.status();
    if (stored->unit_scale == skeleton.unit_scale &&
        stored->SameStructure(skeleton, kSkeletonTolerance)) {
      return id;
    }
  }
  return int64_t{0};
}

Result<int64_t> Library::PutSkeleton(const Skeleton& skeleton) {
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  const std::string key = StructureKey(skeleton);
  auto existing = FindSkeletonLike(skeleton, key);
  if (!existing.ok() || *existing != 0) return existing;

  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto insert = db_.Prepare(
      "INSERT INTO skeletons (name, joint_count, unit_scale, structure_key) VALUES (?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, std::string_view(skeleton.name))
      .Bind(2, int64_t{skeleton.joint_count()})
      .Bind(3, double{skeleton.unit_scale})
      .Bind(4, std::string_view(key));
  MOTIONKB_RETURN_IF_ERROR(insert->Run());
  const int64_t id = db_.LastInsertRowId();

  auto joint = db_.Prepare(
      "INSERT INTO joints (skeleton_id, idx, name, parent, offset_x, offset_y, offset_z, "
      "limit_order, limit_min_0, limit_min_1, limit_min_2, limit_max_0, limit_max_1, "
      "limit_max_2) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!joint.ok()) return joint.status();
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const Joint& jt = skeleton.joints[j];
    joint->Bind(1, id)
        .Bind(2, int64_t{j})
        .Bind(3, std::string_view(jt.name))
        .Bind(4, int64_t{jt.parent})
        .Bind(5, double{jt.offset.x})
        .Bind(6, double{jt.offset.y})
        .Bind(7, double{jt.offset.z});
    if (jt.limits) {
      joint->Bind(8, EulerOrderName(jt.limits->order));
      for (int a = 0; a < 3; ++a) {
        joint->Bind(9 + a, double{jt.limits->min[a]}).Bind(12 + a, double{jt.limits->max[a]});
      }
    }
    MOTIONKB_RETURN_IF_ERROR(joint->Run());
  }
  auto site = db_.Prepare(
      "INSERT INTO end_sites (skeleton_id, idx, parent, offset_x, offset_y, offset_z) "
      "VALUES (?, ?, ?, ?, ?, ?)");
  if (!site.ok()) return site.status();
  for (size_t s = 0; s < skeleton.end_sites.size(); ++s) {
    const EndSite& es = skeleton.end_sites[s];
    site->Bind(1, id)
        .Bind(2, static_cast<int64_t>(s))
        .Bind(3, int64_t{es.parent})
        .Bind(4, double{es.offset.x})
        .Bind(5, double{es.offset.y})
        .Bind(6, double{es.offset.z});
    MOTIONKB_RETURN_IF_ERROR(site->Run());
  }
  MOTIONKB_RETURN_IF_ERROR(savepoint->Release());
  return id;
}

Result<Skeleton> Library::GetSkeleton(int64_t id) {
  auto head = db_.Prepare("SELECT name, joint_count, unit_scale FROM skeletons WHERE id = ?");
  if (!head.ok()) return head.status();
  head->Bind(1, id);
  Status status;
  if (!head->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("skeleton " + std::to_string(id) + " does not exist");
  }
  Skeleton skeleton;
  skeleton.id = id;
  skeleton.name = head->ColumnText(0);
  const int64_t joint_count = head->ColumnInt(1);
  skeleton.unit_scale = static_cast<float>(head->ColumnDouble(2));

  auto joints = db_.Prepare(
      "SELECT idx, name, parent, offset_x, offset_y, offset_z, limit_order, limit_min_0, "
      "limit_min_1, limit_min_2, limit_max_0, limit_max_1, limit_max_2 FROM joints "
      "WHERE skeleton_id = ? ORDER BY idx");
  if (!joints.ok()) return joints.status();
  joints->Bind(1, id);
  while (joints->Step(&status)) {
    if (joints->ColumnInt(0) != static_cast<int64_t>(skeleton.joints.size())) {
      return Status::Corruption("skeleton " + std::to_string(id) + " has a gap in its joints");
    }
    Joint joint;
    joint.name = joints->ColumnText(1);
    joint.parent = static_cast<int>(joints->ColumnInt(2));
    joint.offset = {static_cast<float>(joints->ColumnDouble(3)),
                    static_cast<float>(joints->ColumnDouble(4)),
                    static_cast<float>(joints->ColumnDouble(5))};
    if (!joints->ColumnIsNull(6)) {
      auto order = ParseEulerOrder(joints->ColumnText(6));
      if (!order) {
        return Status::Corruption("skeleton " + std::to_string(id) + " joint '" + joint.name +
                                  "' has an unknown limit order");
      }
      JointLimits limits;
      limits.order = *order;
      for (int a = 0; a < 3; ++a) {
        limits.min[a] = static_cast<float>(joints->ColumnDouble(7 + a));
        limits.max[a] = static_cast<float>(joints->ColumnDouble(10 + a));
      }
      joint.limits = limits;
    }
    skeleton.joints.push_back(std::move(joint));
  }
  if (!status.ok()) return status;
  if (static_cast<int64_t>(skeleton.joints.size()) != joint_count) {
    return Status::Corruption("skeleton " + std::to_string(id) + " lists " +
                              std::to_string(joint_count) + " joints but stores " +
                              std::to_string(skeleton.joints.size()));
  }
  auto sites = db_.Prepare(
      "SELECT parent, offset_x, offset_y, offset_z FROM end_sites WHERE skeleton_id = ? "
      "ORDER BY idx");
  if (!sites.ok()) return sites.status();
  sites->Bind(1, id);
  while (sites->Step(&status)) {
    skeleton.end_sites.push_back(
        {static_cast<int>(sites->ColumnInt(0)),
         {static_cast<float>(sites->ColumnDouble(1)), static_cast<float>(sites->ColumnDouble(2)),
          static_cast<float>(sites->ColumnDouble(3))}});
  }
  if (!status.ok()) return status;
  return skeleton;
}

Result<std::vector<SkeletonInfo>> Library::ListSkeletons() {
  auto rows = db_.Prepare(
      "SELECT s.id, s.name, s.joint_count, s.unit_scale, "
      "(SELECT count(*) FROM clips c WHERE c.skeleton_id = s.id) FROM skeletons s ORDER BY s.id");
  if (!rows.ok()) return rows.status();
  std::vector<SkeletonInfo> out;
  Status status;
  while (rows->Step(&status)) {
    out.push_back({rows->ColumnInt(0), rows->ColumnText(1), static_cast<int>(rows->ColumnInt(2)),
                   static_cast<float>(rows->ColumnDouble(3)), rows->ColumnInt(4)});
  }
  if (!status.ok()) return status;
  return out;
}

Status Library::RenameSkeleton(int64_t id, std::string_view new_name) {
  MOTIONKB_RETURN_IF_ERROR(CheckSkeletonName(new_name));
  auto find = db_.Prepare("SELECT id FROM skeletons WHERE id = ?");
  if (!find.ok()) return find.status();
  find->Bind(1, id);
  Status status;
  if (!find->Step(&status)) {
    if (!status.ok()) return status;
    return Status::NotFound("skeleton #" + std::to_string(id) + " does not exist");
  }
  auto taken = db_.Prepare("SELECT id FROM skeletons WHERE name = ? AND id <> ? LIMIT 1");
  if (!taken.ok()) return taken.status();
  taken->Bind(1, new_name).Bind(2, id);
  if (taken->Step(&status)) {
    return Status::AlreadyExists("skeleton #" + std::to_string(taken->ColumnInt(0)) +
                                 " is already named '" + std::string(new_name) + "'");
  }
  if (!status.ok()) return status;
  auto update = db_.Prepare("UPDATE skeletons SET name = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, new_name).Bind(2, id);
  return update->Run();
}

// ---------------------------------------------------------------- joint limits

Status Library::SetJointLimits(int64_t skeleton_id,
                               const std::map<std::string, std::optional<JointLimits>>& limits) {
  auto skeleton = GetSkeleton(skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  for (const auto& [name, limit] : limits) {
    if (skeleton->FindJoint(name) < 0) {
      return Status::InvalidArgument("skeleton " + std::to_string(skeleton_id) + " has no joint '" +
                                     name + "'");
    }
    if (!limit) continue;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(limit->min[a]) || !std::isfinite(limit->max[a])) {
        return Status::InvalidArgument("joint '" + name + "': limits must be finite");
      }
      if (limit->min[a] > limit->max[a]) {
        return Status::InvalidArgument("joint '" + name + "': axis " + std::to_string(a) +
                                       " has min greater than max");
      }
    }
  }
  auto savepoint = BeginSavepoint();
  if (!savepoint.ok()) return savepoint.status();
  auto update = db_.Prepare(
      "UPDATE joints SET limit_order = ?, limit_min_0 = ?, limit_min_1 = ?, limit_min_2 = ?, "
      "limit_max_0 = ?, limit_max_1 = ?, limit_max_2 = ? WHERE skeleton_id = ? AND name = ?");
  if (!update.ok()) return update.status();
  for (const auto& [name, limit] : limits) {
    if (limit) {
      update->Bind(1, EulerOrderName(limit->order));
      for (int a = 0; a < 3; ++a) {
        update->Bind(2 + a, double{limit->min[a]}).Bind(5 + a, double{limit->max[a]});
      }
    } else {
      for (int col = 1; col <= 7; ++col) update->BindNull(col);
    }
    update->Bind(8, skeleton_id).Bind(9, std::string_view(name));
    MOTIONKB_RETURN_IF_ERROR(update->Run());
  }
  return savepoint->Release();
}

}  // namespace motionkb
