% knowledge.lp -- INT only: what is known of the checks so far, and what a
% candidate plan would still have to ask.  Search control, not C+ laws: no
% rule here changes which plans are feasible (checks.lp decides that through
% unstackable/4 and blocks/2).
%
% Input : the check atoms of checks.lp: moved/2, rot/2, onto/3 (a stack check),
%         blocker/3, ori_is/3 (a reach check's blocker)
%         externals, false by default, so that knowing nothing assigns
%         (almost) nothing:
%                   passes/4, passes_blocks/2: the basis is decided to pass
%                   (with unstackable/4, blocks/2 of checks.lp for those
%                   decided to fail, a basis neither fails nor passes: open);
%                   known/1: the object's shape has been asked;
%                   decided_only: only plans whose checks are all decided;
%         facts of the prior (seeplan.planning.knowing; fixed for a run):
%                   prior_class(O,K): O's candidate shapes are those of class K;
%                   lower_only_class(K,R,Kl,Rp), upper_only_class(K,R,Kl,Rp):
%                   for a stack check of an unknown object of class K lying R
%                   onto an unknown one of class Kl lying Rp, open: an answer
%                   for the lower alone may decide it, so the fewest queries
%                   that may prove it are the lower; or the lower's alone may
%                   not, the upper's may, so they are the upper (else both).
% Output: needs_query/2, open_check/1, and a #minimize over needs_query:
%         the fewest objects whose shapes a candidate still needs.
% (A basis decided to fail forbids the move in checks.lp, so no rule here
% needs to exclude it.)

#program base.
#external passes(O,R,P,Rp) : object(O), object(P), O != P, orient(R), orient(Rp).
#external passes_blocks(B,R) : object(B), orient(R).
#external known(O) : object(O).
#external decided_only.
#defined lower_only_class/4.
#defined upper_only_class/4.
lower_only(O,R,L,Rp) :- prior_class(O,K), prior_class(L,Kl), O != L, lower_only_class(K,R,Kl,Rp).
upper_only(O,R,L,Rp) :- prior_class(O,K), prior_class(L,Kl), O != L, upper_only_class(K,R,Kl,Rp).

#program step(t).

% The objects a plan still has to ask: of an open stack check at t, the
% fewest unknown ones whose answers may prove it (seeplan.feasibility.knowledge,
% Knowledge.proof_queries): with both unknown, the lower or the upper alone
% as the prior's facts say, else both; with one unknown, that one.  (One move
% per step: a step has one stack check at most, so its objects are the moved
% object and the one it goes onto, and a rule per basis decides it is open.)
open_stack(t) :- carry(O,R,t), onto(L,Rp,t), not passes(O,R,L,Rp).
skip_upper(t) :- carry(O,R,t), onto(L,Rp,t), lower_only(O,R,L,Rp), not known(L).
skip_lower(t) :- carry(O,R,t), onto(L,Rp,t), upper_only(O,R,L,Rp), not known(O).
needs_query(O,t) :- moved(O,t), open_stack(t), not known(O), not skip_upper(t).
needs_query(L,t) :- onto(L,_,t), open_stack(t), not known(L), not skip_lower(t).
% of an open reach check, its unknown blocker
needs_query(B,t) :- blocker(B,_,t), ori_is(B,Rb,t-1), not passes_blocks(B,Rb), not known(B).
#minimize { 1,O : needs_query(O,t) }.

% A step has an open check exactly when it needs a query: an open basis needs
% one (an open stack check one of its unknown objects at least, an open reach
% check its unknown blocker), and only an open basis needs one.
open_check(t) :- needs_query(_,t).
% only plans that need no new query
:- decided_only, open_check(t).

% Search control: decide first that a step needs no new query (a plan that
% needs none is the cheapest; the #minimize then has less to improve on).
#heuristic needs_query(X,t) : object(X). [1, false]
