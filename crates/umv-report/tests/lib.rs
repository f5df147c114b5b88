//! Integration tests of umv-report.
