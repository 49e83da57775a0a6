//! render: under construction.
