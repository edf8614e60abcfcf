/* The OpenAPI document of the daemon (GET /api).  Its one home is server/openapi.json, a real
 * file; scripts/embed.sh turns it into a byte array at build time
 * ($(BUILD)/gen/openapi.gen.h, see the Makefile rule), as the UI's files are.  docs/server.md
 * ("OpenAPI") says how to add a process to it. */
#include "server.h"

#include "openapi.gen.h"

const srv_asset srv_openapi_doc[1] = {OPENAPI_ASSET_TABLE};
