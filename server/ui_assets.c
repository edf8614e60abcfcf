/* Static files of the browser UI (GET / and GET /ui/...).  The sources are real files under
 * ui/ (index.html, app.js, app.css); scripts/embed.sh turns them into byte arrays at build
 * time ($(BUILD)/gen/ui_assets.gen.h, see the Makefile rule), so the daemon serves them from
 * the binary and fetches nothing at run time.  Owned by the UI engineer (docs/ui.md). */
#include "server.h"

#include "ui_assets.gen.h"

const srv_asset srv_ui_assets[] = {
    UI_ASSET_TABLE
    {.path = NULL},
};
