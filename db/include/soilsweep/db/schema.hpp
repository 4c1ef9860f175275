#pragma once
// Schema of the soil-response database and its migrations (PRAGMA user_version).
namespace soilsweep::db {

class Database;

// The version this build writes and reads.
int schema_version();

// Brings a read-write database to schema_version(), one transaction per step. A file newer than
// this build is refused with an error naming both versions; nothing is changed then.
void migrate(Database& db);

}  // namespace soilsweep::db
