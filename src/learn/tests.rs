//! Tests of the learners on hand-built reference MDPs.
