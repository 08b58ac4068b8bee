#include "server/router.h"

#include <gtest/gtest.h>

namespace rl::server {
namespace {

Response Named(const std::string& name) {
  Response r;
  r.body = name;
  return r;
}

Router MakeRouter() {
  Router router;
  router.Add("GET", "/api/v1/tiles", [](const Request&) { return Named("list"); });
  router.Add("GET", "/api/v1/tiles/{id}", [](const Request&) { return Named("tile"); });
  router.Add("GET", "/api/v1/tiles/{id}/changes", [](const Request&) { return Named("changes"); });
  router.Add("POST", "/api/v1/tiles/{id}/changes", [](const Request&) { return Named("post"); });
  return router;
}

Request Req(const std::string& method, const std::string& path) {
  Request r;
  r.method = method;
  r.path = path;
  return r;
}

TEST(Router, MatchesLiteralAndParameterSegments) {
  const Router router = MakeRouter();
  Request list = Req("GET", "/api/v1/tiles");
  Router::Result r = router.Route(&list);
  ASSERT_EQ(r.outcome, Router::Outcome::kMatched);
  EXPECT_EQ((*r.handler)(list).body, "list");
  EXPECT_EQ(r.route, "/api/v1/tiles");

  Request tile = Req("GET", "/api/v1/tiles/12345");
  r = router.Route(&tile);
  ASSERT_EQ(r.outcome, Router::Outcome::kMatched);
  EXPECT_EQ((*r.handler)(tile).body, "tile");
  ASSERT_NE(tile.PathParam("id"), nullptr);
  EXPECT_EQ(*tile.PathParam("id"), "12345");
  EXPECT_EQ(r.route, "/api/v1/tiles/{id}");

  Request changes = Req("GET", "/api/v1/tiles/q1203/changes");
  r = router.Route(&changes);
  ASSERT_EQ(r.outcome, Router::Outcome::kMatched);
  EXPECT_EQ((*r.handler)(changes).body, "changes");
  EXPECT_EQ(*changes.PathParam("id"), "q1203");
}

TEST(Router, UnknownPathsAreNotFoundWithABoundedLabel) {
  const Router router = MakeRouter();
  for (const char* path : {"/", "/api", "/api/v1/tile", "/api/v1/tiles/1/2/3", "/api/v1/tiles/",
                           "//api/v1/tiles", "/api/v1/tiles/1/changes/"}) {
    Request r = Req("GET", path);
    const Router::Result result = router.Route(&r);
    EXPECT_EQ(result.outcome, Router::Outcome::kNotFound) << path;
    EXPECT_EQ(result.route, "unmatched") << path;
  }
}

TEST(Router, WrongMethodIsNotAllowedAndListsTheMethodsOfThatRoute) {
  const Router router = MakeRouter();
  Request del = Req("DELETE", "/api/v1/tiles/7");
  Router::Result r = router.Route(&del);
  EXPECT_EQ(r.outcome, Router::Outcome::kMethodNotAllowed);
  EXPECT_EQ(r.allow, "GET, HEAD");
  EXPECT_EQ(r.route, "/api/v1/tiles/{id}");

  Request put = Req("PUT", "/api/v1/tiles/7/changes");
  r = router.Route(&put);
  EXPECT_EQ(r.outcome, Router::Outcome::kMethodNotAllowed);
  EXPECT_EQ(r.allow, "GET, HEAD, POST");
}

TEST(Router, HeadIsAnsweredByTheGetRoute) {
  const Router router = MakeRouter();
  Request head = Req("HEAD", "/api/v1/tiles/7");
  const Router::Result r = router.Route(&head);
  ASSERT_EQ(r.outcome, Router::Outcome::kMatched);
  EXPECT_EQ((*r.handler)(head).body, "tile");
}

TEST(Router, PatternsAreListedOnceInOrder) {
  const Router router = MakeRouter();
  EXPECT_EQ(router.Patterns(), (std::vector<std::string>{"/api/v1/tiles", "/api/v1/tiles/{id}",
                                                         "/api/v1/tiles/{id}/changes"}));
}

}  // namespace
}  // namespace rl::server
