//! Placeholder so the workspace manifest parses; replaced by the allocation test.
