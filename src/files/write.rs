//! Writing output files: whole or not at all, no overwrite without `force`,
//! no symlink followed.
