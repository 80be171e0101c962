//! Reading input files: regular files only, with a size limit.
