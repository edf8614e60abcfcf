/* Static files of the browser UI (GET / and GET /ui/...).  A placeholder page until the UI
 * lands: the UI engineer replaces this file (same table, same names). */
#include "server.h"

static const char index_html[] =
    "<!doctype html>\n"
    "<html lang=\"en\">\n"
    "<head>\n"
    "<meta charset=\"utf-8\">\n"
    "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    "<title>flexascent</title>\n"
    "<style>body{font-family:sans-serif;max-width:44em;margin:2em auto;padding:0 1em;"
    "line-height:1.5}code{background:#eee;padding:0 .2em}</style>\n"
    "</head>\n"
    "<body>\n"
    "<h1>flexascent</h1>\n"
    "<p>Launch-vehicle response and bending loads in detailed wind profiles.</p>\n"
    "<p>The browser UI is not installed yet. The service is an OGC API &ndash; Processes "
    "server:</p>\n"
    "<ul>\n"
    "<li><a href=\"/?f=json\">landing page (JSON)</a></li>\n"
    "<li><a href=\"/processes/flight\">the flight process</a> (its description embeds an "
    "example job spec)</li>\n"
    "<li><a href=\"/jobs\">jobs</a></li>\n"
    "<li><a href=\"/health\">health</a>, <a href=\"/metrics\">metrics</a></li>\n"
    "</ul>\n"
    "<p>Run a job: <code>curl -X POST -H 'Content-Type: application/json' -H 'Prefer: "
    "respond-async' --data '{\"inputs\": SPEC}' /processes/flight/execution</code></p>\n"
    "</body>\n"
    "</html>\n";

const srv_asset srv_ui_assets[] = {
    {.path = "/", .content_type = "text/html; charset=utf-8",
     .data = (const unsigned char *)index_html, .len = sizeof index_html - 1},
    {.path = NULL},
};
