/* A client of umv serve written against another DDS implementation, Cyclone DDS (C API,
   types generated from idl/linerides.idl by Cyclone's idlc): reads states, rides at 1 m/s
   (a stunt is triggered while riding, as in training), triggers a MiniHop, waits for its
   result. Prints one JSON line; exit 0 when the result came.
   Usage: cyclone_client DOMAIN (Cyclone's configuration comes from CYCLONEDDS_URI). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "dds/dds.h"
#include "linerides.h"

int main(int argc, char** argv) {
  const int domain = argc > 1 ? atoi(argv[1]) : 0;
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) { fprintf(stderr, "participant: %s\n", dds_strretcode(-pp)); return 1; }
  dds_entity_t t_state = dds_create_topic(pp, &linerides_RobotState_desc, "linerides/state", NULL, NULL);
  dds_entity_t t_stunt = dds_create_topic(pp, &linerides_StuntCommand_desc, "linerides/stunt", NULL, NULL);
  dds_entity_t t_drive = dds_create_topic(pp, &linerides_DriveCommand_desc, "linerides/drive", NULL, NULL);
  dds_entity_t t_result = dds_create_topic(pp, &linerides_StuntResult_desc, "linerides/result", NULL, NULL);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_entity_t r_state = dds_create_reader(pp, t_state, q, NULL);
  dds_reset_qos(q);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_entity_t r_result = dds_create_reader(pp, t_result, q, NULL);
  dds_reset_qos(q);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_entity_t w_stunt = dds_create_writer(pp, t_stunt, q, NULL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 256);
  dds_entity_t w_drive = dds_create_writer(pp, t_drive, q, NULL);
  dds_delete_qos(q);
  int states = 0, driving = 0, sent = 0, got = 0;
  for (int i = 0; i < 400 && !got; ++i) {  /* 20 s at most */
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    while (dds_take(r_state, samples, info, 1, 1) > 0) {
      if (info[0].valid_data) ++states;
      dds_return_loan(r_state, samples, 1);
      samples[0] = NULL;
    }
    dds_publication_matched_status_t pm, dm;
    dds_get_publication_matched_status(w_drive, &dm);
    if (!driving && states >= 10 && dm.current_count > 0) {
      linerides_DriveCommand d = {"cyclone", 1, 1.0, 0.0, 0.5, 0.5};
      if (dds_write(w_drive, &d) == DDS_RETCODE_OK) driving = states;
    }
    dds_get_publication_matched_status(w_stunt, &pm);
    if (!sent && driving && states >= driving + 150 && pm.current_count > 0) {  /* 3 s riding */
      linerides_StuntCommand c = {"cyclone", "cyclone-1", "minihop"};
      if (dds_write(w_stunt, &c) == DDS_RETCODE_OK) sent = 1;
    }
    while (dds_take(r_result, samples, info, 1, 1) > 0) {
      const linerides_StuntResult* r = samples[0];
      if (info[0].valid_data && strcmp(r->request_id, "cyclone-1") == 0) {
        printf("{\"states\": %d, \"stunt\": \"%s\", \"success\": %s, \"failure_reason\": \"%s\"}\n", states,
               r->stunt, r->success ? "true" : "false", r->failure_reason);
        got = 1;
      }
      dds_return_loan(r_result, samples, 1);
      samples[0] = NULL;
    }
    dds_sleepfor(DDS_MSECS(50));
  }
  if (!got) printf("{\"states\": %d, \"sent\": %d, \"result\": null}\n", states, sent);
  dds_delete(pp);
  return got ? 0 : 1;
}
