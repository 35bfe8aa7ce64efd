//! glTF 2.0 import of skinned characters and animation sampling. OWNER: glTF/CLI helper (issue 5).
