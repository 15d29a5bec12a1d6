#pragma once
/// @file
/// `fftuned export` and `fftuned import` (docs/export-format.md): the command-line side of the
/// history archives. main.cc parses the flags and calls these.

#include <string>

#include "storage/repository.h"

namespace fftune::server {

/// Exports axis_id's history from the storage at storage_url to output ("-": standard output,
/// refused when it is a terminal). Prints a summary (counts, bytes, seconds) to standard error.
/// @return the exit status: 0, or 1 with an error logged (no such axis, storage or write failure).
int export_history_command(const std::string& storage_url, storage::Id axis_id, const std::string& output);

/// Reads the archive at input ("-": standard input) completely and checks it, then opens the
/// storage at storage_url and imports it in one transaction. Prints what was inserted and what
/// was already there. A corrupt file, or a conflict with the target, writes nothing.
/// @return the exit status: 0, or 1 with an error logged naming what is wrong.
int import_history_command(const std::string& storage_url, const std::string& input);

}  // namespace fftune::server
