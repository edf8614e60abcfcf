/* Names and unit classes of the scalar histories (from FA_HIST_LIST), and unit labels. */
#include "flexascent.h"

#include <string.h>

static const char *const hist_names[FA_H_COUNT] = {
#define FA_X_NAME(id, name, unit) name,
    FA_HIST_LIST(FA_X_NAME)
#undef FA_X_NAME
};

static const char *const hist_units[FA_H_COUNT] = {
#define FA_X_UNIT(id, name, unit) unit,
    FA_HIST_LIST(FA_X_UNIT)
#undef FA_X_UNIT
};

const char *fa_hist_name(int id)
{
    return id >= 0 && id < FA_H_COUNT ? hist_names[id] : NULL;
}

const char *fa_hist_unit_class(int id)
{
    return id >= 0 && id < FA_H_COUNT ? hist_units[id] : NULL;
}

/* Unit classes: L length, M mass, F force, s time; products with '*', powers as digits. */
static const struct {
    const char *cls, *us, *si;
} unit_labels[] = {
    {"1", "1", "1"},
    {"s", "s", "s"},
    {"deg", "deg", "deg"},
    {"deg/s", "deg/s", "deg/s"},
    {"rad", "rad", "rad"},
    {"Hz", "Hz", "Hz"},
    {"L", "ft", "m"},
    {"L/s", "ft/s", "m/s"},
    {"L/s2", "ft/s^2", "m/s^2"},
    {"L2", "ft^2", "m^2"},
    {"M", "slug", "kg"},
    {"M/s", "slug/s", "kg/s"},
    {"M/L", "slug/ft", "kg/m"},
    {"M/L3", "slug/ft^3", "kg/m^3"},
    {"M*L2", "slug*ft^2", "kg*m^2"},
    {"F", "lbf", "N"},
    {"F/L2", "lbf/ft^2", "N/m^2"},
    {"F*L", "lbf*ft", "N*m"},
    {"F*L2", "lbf*ft^2", "N*m^2"},
    {"F/L", "lbf/ft", "N/m"},
    {"F/L2*deg", "lbf/ft^2*deg", "N/m^2*deg"},
};

const char *fa_unit_label(const char *unit_class, fa_units u)
{
    if (!unit_class) return "";
    for (size_t i = 0; i < sizeof unit_labels / sizeof unit_labels[0]; i++)
        if (strcmp(unit_labels[i].cls, unit_class) == 0)
            return u == FA_UNITS_SI ? unit_labels[i].si : unit_labels[i].us;
    return unit_class; /* unknown class: echo it rather than fail */
}
