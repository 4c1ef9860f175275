# soilsweep worker module (see docs/DESIGN.md).

# --- SimSpec -> dem::Config: the one place where the engine's config is built (owned with dem/) ---
# (target soilsweep_simconfig: added by the DEM engine work)

# --- the worker daemon (owned with the service: scheduler/, db/) ---
# (target soilsweep_worker: added by the sweep-service work)
