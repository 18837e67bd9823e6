// Strict YAML configuration reader (the only YAML reader of balins; see
// docs/design.md: only core/ reads YAML).
//
// A small, generic layer over yaml-cpp (which this header does not expose)
// that turns every configuration mistake into an exception naming the file,
// the line and the full key path:
//   - a missing required key, a value of the wrong type (a string where a
//     number is expected, 1.5 where an integer is expected), a NaN/inf,
//     a list of the wrong length;
//   - an unknown key: every accessor marks the key it reads as consumed, and
//     YamlDocument::requireAllConsumed() rejects any key nobody read (the
//     usual cause is a typo such as `rat:` for `rate:`);
//   - a rotation written as a bare 4-vector. Quaternion component order is
//     the most common silent error of LiDAR-inertial configs (FF-LINS writes
//     [x, y, z, w]), so a rotation is accepted only as
//       { q_wxyz: [w, x, y, z] }   or   { R: [r00, r01, ..., r22] }  (row-major).
//
// Usage:
//   auto doc = config::YamlDocument::loadFile("seq.yaml");
//   config::YamlMap root = doc.root();
//   double rate = root.getMap("imu").getDouble("rate", 200.0);
//   ...
//   doc.requireAllConsumed();   // after everything was read
//
// Key paths in messages are dotted from the root: "lidar.mount.q_wxyz",
// list elements as "scenes[2].name".
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace balins::config {

// Every error of this reader (and of callers' validation through
// YamlMap::fail) is a ConfigError whose what() starts with "file:line:".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
struct DocumentState;
struct NodeRef;
}  // namespace detail

class YamlMap;

class YamlDocument {
 public:
  // Parses a file; a missing or unparsable file is a ConfigError naming it.
  static YamlDocument loadFile(const std::string& path);
  // Parses text; source_name stands for the file name in messages.
  static YamlDocument parse(const std::string& text, const std::string& source_name);

  // The top-level mapping (an empty document is an empty map).
  YamlMap root() const;
  // Throws a ConfigError listing every key that no accessor has read.
  void requireAllConsumed() const;
  // The same for one top-level section only, or for everything but it: for
  // a file that two readers share (an estimator config with a `sensors:`
  // section read by the sensor-setup reader).
  void requireAllConsumedUnder(const std::string& top_level_key) const;
  void requireAllConsumedExcept(const std::string& top_level_key) const;
  const std::string& sourceName() const;

 private:
  explicit YamlDocument(std::shared_ptr<detail::DocumentState> state);
  // Top-level keys for which keep(key) is false are not checked.
  template <class Keep>
  void requireConsumed(const Keep& keep) const;
  std::shared_ptr<detail::DocumentState> state_;
};

// A view of one YAML mapping. Cheap to copy; shares its document's state.
class YamlMap {
 public:
  bool has(const std::string& key) const;
  // The keys present in this map, in file order (does not consume them).
  std::vector<std::string> keys() const;

  // Required accessors throw when the key is missing; the overloads with a
  // fallback return it when the key is absent (a present but malformed
  // value is still an error).
  double getDouble(const std::string& key) const;
  double getDouble(const std::string& key, double fallback) const;
  int getInt(const std::string& key) const;
  int getInt(const std::string& key, int fallback) const;
  bool getBool(const std::string& key) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key) const;
  std::string getString(const std::string& key, const std::string& fallback) const;
  // A list of numbers; expected_size 0 accepts any length.
  std::vector<double> getDoubles(const std::string& key, std::size_t expected_size = 0) const;
  Eigen::Vector3d getVector3(const std::string& key) const;
  Eigen::Vector3d getVector3(const std::string& key, const Eigen::Vector3d& fallback) const;

  // The rotation stored under `key`, a map holding exactly one of q_wxyz or R
  // (see the file comment). A q_wxyz of norm off 1 by more than 1e-3, or an R
  // that is not orthonormal with det +1 within 1e-3, is an error.
  Eigen::Quaterniond getRotation(const std::string& key) const;
  Eigen::Quaterniond getRotation(const std::string& key, const Eigen::Quaterniond& fallback) const;
  // The rotation written directly in this map (its q_wxyz or R key), e.g.
  // for `mount: {p: [..], q_wxyz: [..]}` call mount.readRotation().
  Eigen::Quaterniond readRotation() const;
  bool hasRotation() const;  // this map holds q_wxyz or R

  // A nested mapping; getMapOrEmpty returns an empty map when absent.
  YamlMap getMap(const std::string& key) const;
  YamlMap getMapOrEmpty(const std::string& key) const;
  // A list of mappings.
  std::vector<YamlMap> getMapList(const std::string& key) const;

  // Dotted path of this map ("" for the root) and of one of its keys.
  const std::string& path() const;
  std::string keyPath(const std::string& key) const;
  // Throws a ConfigError "file:line: key 'path.key': message" (the line of
  // the key when present, else of this map). For callers' range checks.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  friend class YamlDocument;
  YamlMap(std::shared_ptr<detail::DocumentState> state, std::shared_ptr<const detail::NodeRef> node,
          std::string path);
  std::shared_ptr<detail::DocumentState> state_;
  std::shared_ptr<const detail::NodeRef> node_;
  std::string path_;
};

}  // namespace balins::config
