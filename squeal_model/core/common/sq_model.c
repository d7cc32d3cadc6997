/* The serialized-state header shared by the models (see sq_model.h). */
#include "sq_model.h"

#include <stdio.h>
#include <string.h>

unsigned long long sq_fnv1a(const void *data, size_t n, unsigned long long h)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; ++i) { h ^= p[i]; h *= 1099511628211ULL; }
    return h;
}

void sq_state_header_fill(sq_state_header *h, unsigned int model_id, unsigned long long layout,
                          const unsigned char *payload, size_t payload_size)
{
    memset(h, 0, sizeof *h);
    memcpy(h->magic, "SQSTATE", 8);
    h->version = SQ_STATE_VERSION;
    h->endian = 0x01020304u;
    h->double_size = (unsigned int)sizeof(double);
    h->model_id = model_id;
    h->layout = layout;
    h->payload = payload_size;
    h->checksum = sq_fnv1a(payload, payload_size, SQ_FNV_OFFSET);
}

int sq_state_header_check(const unsigned char *buf, size_t size, unsigned int model_id,
                          unsigned long long layout, size_t payload_size, char *err, size_t errlen)
{
    sq_state_header h;
    if (!buf) { snprintf(err, errlen, "serialized state is a null pointer"); return -1; }
    if (size < sizeof h) {
        snprintf(err, errlen, "serialized state has %lu bytes; a state has at least %lu (truncated?)",
                 (unsigned long)size, (unsigned long)sizeof h);
        return -1;
    }
    memcpy(&h, buf, sizeof h);
    if (memcmp(h.magic, "SQSTATE", 8) != 0) { snprintf(err, errlen, "serialized state: not a squeal_model state"); return -1; }
    if (h.endian != 0x01020304u) { snprintf(err, errlen, "serialized state was written on a machine of the other byte order"); return -1; }
    if (h.version != SQ_STATE_VERSION) {
        snprintf(err, errlen, "serialized state has version %u; this FMU reads version %u", h.version, SQ_STATE_VERSION);
        return -1;
    }
    if (h.double_size != sizeof(double)) { snprintf(err, errlen, "serialized state has %u-byte doubles", h.double_size); return -1; }
    if (h.model_id != model_id) { snprintf(err, errlen, "serialized state belongs to another model"); return -1; }
    if (h.layout != layout) {
        snprintf(err, errlen, "serialized state was saved by an instance set up differently (modal base, time "
                 "step, scheme or monitor window); set the same parameters before restoring it");
        return -1;
    }
    if (h.payload != payload_size || size != sizeof h + payload_size) {
        snprintf(err, errlen, "serialized state has %lu bytes; expected %lu (truncated or foreign)",
                 (unsigned long)size, (unsigned long)(sizeof h + payload_size));
        return -1;
    }
    if (sq_fnv1a(buf + sizeof h, payload_size, SQ_FNV_OFFSET) != h.checksum) {
        snprintf(err, errlen, "serialized state is corrupted (checksum mismatch)");
        return -1;
    }
    return 0;
}
