% knowledge.lp -- INT only: what is known of the checks so far, and what a
% candidate plan would still have to ask.  Search control, not C+ laws: no
% rule here changes which plans are feasible (checks.lp decides that through
% unstackable/4 and blocks/2).
%
% Input : the check atoms of checks.lp: carry/3, onto/3 (a stack check),
%         blocker/3, ori_is/3 (a reach check's blocker), reach_blocker/4 and
%         part/4 (with reach_parts), rests/5, bears/3
%         (a carry check, with towers)
%         externals, false by default, so that knowing nothing assigns
%         (almost) nothing:
%                   passes/4, passes_blocks/2 or /5, passes_carry/5: the basis is
%                   decided to pass
%                   (with unstackable/4, blocks/2 of checks.lp for those
%                   decided to fail, a basis neither fails nor passes: open);
%                   known/1: the object's shape has been asked;
%                   decided_only: only plans whose checks are all decided;
%         facts stack_odds/3 (see below); or, with settled (checks.lp), the facts
%         open_basis/1: the bases open when the planner was built, the only ones
%         with externals here
% Output: needs_query/2, open_check/1, and a #minimize over needs_query:
%         the fewest objects whose shapes a candidate still needs.
% (A basis decided to fail forbids the move in checks.lp, so no rule here
% needs to exclude it.)

#program base.
#external passes(O,R,P,Rp) : object(O), object(P), O != P, orient(R), orient(Rp), not settled.
#external passes_blocks(B,R) : object(B), orient(R), not settled.
#external passes_blocks(B,Rb,O,Ro,S) : reach_parts, object(B), object(O), B != O, may_block(Rb,Ro,S), not settled.
#external passes_carry(X,R,Y,Ry,K) : towers, object(X), object(Y), X != Y, orient(R), orient(Ry), load(K), not settled.
#external passes_carry(X,R,0,0,K) : towers, object(X), orient(R), load(K), not settled.
% Settled (checks.lp's open_basis/1): only a basis still open when the planner was built can be
% decided later; one decided then to fail is a fact of checks.lp, one decided to pass has no atom.
#external passes(O,R,P,Rp) : open_basis(unstackable(O,R,P,Rp)).
#external passes_blocks(B,R) : open_basis(blocks(B,R)).
#external passes_blocks(B,Rb,O,Ro,S) : open_basis(blocks(B,Rb,O,Ro,S)).
#external passes_carry(X,R,Y,Ry,K) : open_basis(overload(X,R,Y,Ry,K)).
#external known(O) : object(O).
#external decided_only.
#defined stack_odds/3. #defined settled/0. #defined open_basis/1.

#program step(t).

% The objects a plan still has to ask: every unknown object an open check of
% it needs -- of a stack check, the moved object and the one it goes onto
% (one move per step: a step has one stack check at most, and one rule per
% basis decides it is open); of a reach check, its blocker.
open_stack(t) :- carry(O,R,t), onto(L,Rp,t), not passes(O,R,L,Rp), not settled.
open_stack(t) :- carry(O,R,t), onto(L,Rp,t), open_basis(unstackable(O,R,L,Rp)), not passes(O,R,L,Rp).
needs_query(O,t) :- moved(O,t), open_stack(t), not known(O).
needs_query(L,t) :- onto(L,_,t), open_stack(t), not known(L).
needs_query(B,t) :- blocker(B,_,t), ori_is(B,Rb,t-1), not passes_blocks(B,Rb), not known(B), not settled.
needs_query(B,t) :- blocker(B,_,t), ori_is(B,Rb,t-1), open_basis(blocks(B,Rb)), not passes_blocks(B,Rb),
                    not known(B).
% of a reach check under a measured relation, its blocker and the part in the hand
open_reach(K,B,t) :- reach_blocker(K,S,B,t), ori_is(B,Rb,t-1), part(K,O,Ro,t), may_block(Rb,Ro,S),
                     not passes_blocks(B,Rb,O,Ro,S), not settled.
open_reach(K,B,t) :- reach_blocker(K,S,B,t), ori_is(B,Rb,t-1), part(K,O,Ro,t),
                     open_basis(blocks(B,Rb,O,Ro,S)), not passes_blocks(B,Rb,O,Ro,S).
needs_query(B,t) :- open_reach(_,B,t), not known(B).
needs_query(O,t) :- open_reach(K,_,t), part(K,O,_,t), not known(O).
% of a carry check, the object that bears the load and its support
open_carry(X,Y,t) :- rests(X,R,Y,Ry,t), bears(X,K,t), not passes_carry(X,R,Y,Ry,K), not settled.
open_carry(X,Y,t) :- rests(X,R,Y,Ry,t), bears(X,K,t), open_basis(overload(X,R,Y,Ry,K)),
                     not passes_carry(X,R,Y,Ry,K).
needs_query(X,t) :- open_carry(X,_,t), not known(X).
needs_query(Y,t) :- open_carry(_,Y,t), object(Y), not known(Y).
#minimize { 1@2,O : needs_query(O,t) }.
% Among plans that need as many: the open stack checks most likely to pass
% (stack_odds(R,Rp,W): W grows as the share of the prior's shape pairs that
% stand, one lying R on one lying Rp, falls; facts of seeplan.planning.knowing).
#minimize { W@1,t : open_stack(t), carry(_,R,t), onto(_,Rp,t), stack_odds(R,Rp,W) }.

% A step has an open check exactly when it needs a query: an open basis needs
% one (an open check needs one of its objects unknown at least), and only an
% open basis needs one.
open_check(t) :- needs_query(_,t).
% only plans that need no new query
:- decided_only, open_check(t).

% Search control: decide first that a step needs no new query (a plan that
% needs none is the cheapest; the #minimize then has less to improve on).
#heuristic needs_query(X,t) : object(X). [1, false]
