/* A user config header (ZCAL_USER_CONFIG) for the add_subdirectory consumer
 * test: zcal_config.h includes it first, in the library and in the consumer.
 * consumer.c checks that both see the knob (ZCAL_CONSUMER_MAX_VIEWS). */
#ifndef CONSUMER_CONFIG_H
#define CONSUMER_CONFIG_H
#define ZCAL_MAX_VIEWS 12u
#endif
