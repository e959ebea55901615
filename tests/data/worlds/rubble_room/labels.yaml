# Labels of the rubble_room world (docs/scenes.md). The ArUco marker links (marker_<id>_<k>,
# ArucoVisualMarker<id> materials) are labelled by their id without a rule.
rules:
  - {pattern: "lying_human::body", label: human}
  - {pattern: "crate_*", label: rubble}
